#!/usr/bin/env bash
# Regenerates every study table and figure (docs/studies.md):
#   studies/run.sh quick|full [--cores N] [--study NAME[,NAME...]] [--slurm [PARTITION]] [-- SNAKEMAKE ARGS]
# quick: smoke meshes, short windows (CI runs it); full: the default meshes (results committed).
# Builds parabench first (scripts/setup.sh: Debian packages, configure, build; quick when done).
# Only what changed is rerun (Snakemake: a run whose command or binary changed; an aggregate whose
# runs, configuration or code changed). --slurm submits every run to SLURM (profiles/slurm).
# PARABENCH_BUILD=DIR uses (and builds) that build tree instead of build/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
top="$(cd "$here/.." && pwd)"
tier="${1:-}"
case "$tier" in
  quick|full) shift ;;
  *) echo "usage: studies/run.sh quick|full [--cores N] [--study NAME,...] [--slurm [PARTITION]] [-- ARGS]" >&2; exit 2 ;;
esac
cores="$(nproc 2>/dev/null || echo 2)"
studies=""
slurm=""
extra=()
while (($#)); do
  case "$1" in
    --cores) cores="${2:?--cores: missing value}"; shift 2 ;;
    --study) studies="${2:?--study: missing value}"; shift 2 ;;
    --slurm)
      if [[ -n "${2:-}" && "${2:0:2}" != "--" ]]; then slurm="$2"; shift 2; else slurm=debug; shift; fi ;;
    --) shift; extra=("$@"); break ;;
    *) echo "studies/run.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ "$cores" =~ ^[1-9][0-9]*$ ]] || { echo "studies/run.sh: --cores: expected a positive integer, got '$cores'" >&2; exit 2; }

build="${PARABENCH_BUILD:-$top/build}"
bash "$top/scripts/setup.sh" "$build" >/dev/null
command -v snakemake >/dev/null || { echo "studies/run.sh: snakemake is missing (scripts/setup.sh installs it)" >&2; exit 1; }

conf=(tier="$tier" parabench="$build/src/app/parabench")
[[ -n "$studies" ]] && conf+=(studies="$studies")
args=(-s "$here/Snakefile" -d "$here" --cores "$cores" --config "${conf[@]}" --rerun-incomplete --keep-going
      --printshellcmds --quiet)
if [[ -n "$slurm" ]]; then
  mkdir -p "$here/slurm-logs"
  args+=(--profile "$here/profiles/slurm" --default-resources "slurm_partition='$slurm'")
fi
start=$(date +%s)
PYTHONPATH="$here${PYTHONPATH:+:$PYTHONPATH}" snakemake "${args[@]}" "${extra[@]}"
echo "studies/run.sh $tier: done in $(( $(date +%s) - start )) s; results in studies/results/$tier/"
