#!/usr/bin/env bash
# The library layers by their symbols: no symbol that para::integrators needs is defined in
# para::fe, para::io or para::cli, and none that para::problems needs in para::io or para::cli
# (their links say so; this shows the code agrees). The method is shown to see a real dependency:
# para::io does need symbols of para::fe.
#   usage: tests/check_layers.sh NM LIBDIR   (LIBDIR holds libpara_*.a under src/, integrators/, problems/)
set -euo pipefail
nm="$1"
lib="$2"
defined() { "$nm" -C --defined-only "$@" 2>/dev/null | awk '$2 ~ /^[TWVBDR]$/ {$1=""; $2=""; print substr($0, 3)}' | sort -u; }
undefined() { "$nm" -C --undefined-only "$@" 2>/dev/null | awk '{$1=""; print substr($0, 2)}' | sort -u; }
base="$lib/src/libpara_base.a"; fe="$lib/src/libpara_fe.a"; io="$lib/src/libpara_io.a"; cli="$lib/src/libpara_cli.a"
integ="$lib/integrators/libpara_integrators.a"; problems="$lib/problems/libpara_problems.a"
for f in "$base" "$fe" "$io" "$cli" "$integ" "$problems"; do [ -f "$f" ] || { echo "layers: no $f" >&2; exit 1; }; done
status=0
check() {  # check NAME NEEDS-LIB FORBIDDEN-LIBS...
  local name="$1" needs="$2"; shift 2
  local hits
  hits="$(comm -12 <(undefined "$needs") <(defined "$@"))"
  if [ -n "$hits" ]; then
    echo "layers: $name uses symbols of a layer it must not link:" >&2
    echo "$hits" | head -20 >&2
    status=1
  else
    echo "layers: $name needs nothing from $(basename -a "$@" | tr '\n' ' ')"
  fi
}
check para::integrators "$integ" "$fe" "$io" "$cli"
check para::problems "$problems" "$io" "$cli"
check para::fe "$fe" "$io" "$cli"
# The control: io's use of fe is seen.
if [ -z "$(comm -12 <(undefined "$io") <(defined "$fe"))" ]; then
  echo "layers: the check sees no symbol of para::fe in para::io, which uses StructuralModel: the check is broken" >&2
  status=1
fi
exit $status
