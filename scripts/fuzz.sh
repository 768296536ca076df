#!/usr/bin/env bash
# Fuzzes the readers of user input (JSON, Gmsh MSH, scene files, run configurations) with libFuzzer for a bounded time
# each: builds tests/fuzz with clang (-fsanitize=fuzzer,address,undefined) in its own folder, then
# runs every target from its seed corpus (tests/fuzz/corpus/<reader>/, read only: new inputs go to
# a scratch corpus in the build folder). A crash, a sanitizer finding or an exception other than
# InputError fails the script; the input is left in BUILD/artifacts/ (add it to the seed corpus with
# a regression test once fixed).
#   usage: scripts/fuzz.sh [seconds per target, default 30] [build-dir, default build-fuzz]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-30}"
build="${2:-$here/build-fuzz}"
jobs="$(nproc 2>/dev/null || echo 2)"
command -v clang++ >/dev/null || { echo "fuzz: clang++ is needed (scripts/setup.sh installs it)" >&2; exit 1; }

start=$(date +%s)
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPARA_FUZZ=ON \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$build" -j "$jobs" --target fuzz_json fuzz_gmsh fuzz_scene fuzz_config
echo "fuzz: build took $(( $(date +%s) - start )) s"

mkdir -p "$build/artifacts"
status=0
for reader in json gmsh scene config; do
  scratch="$build/corpus/$reader"
  mkdir -p "$scratch"
  dict=()
  [ -f "$here/tests/fuzz/$reader.dict" ] && dict=(-dict="$here/tests/fuzz/$reader.dict")
  log="$build/fuzz_$reader.log"
  echo "fuzz: $reader for $seconds s"
  if ! "$build/tests/fuzz/fuzz_$reader" -max_total_time="$seconds" -max_len=8192 -timeout=10 \
       -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/artifacts/$reader-" \
       "${dict[@]}" "$scratch" "$here/tests/fuzz/corpus/$reader" >"$log" 2>&1; then
    echo "fuzz: $reader FAILED; the log is $log, the input in $build/artifacts/" >&2
    tail -n 40 "$log" >&2
    status=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec" "$log" | sed "s/^/fuzz: $reader /" || true
done
echo "fuzz: done in $(( $(date +%s) - start )) s"
exit $status
