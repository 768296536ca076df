#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), runs the whole test suite with CTest, fuzzes the input
# readers for 20 s each (scripts/fuzz.sh, in build-fuzz/), then runs the quick tier of the studies
# end to end (studies/run.sh quick) and checks its tables (studies/check_results.py).
#   usage: scripts/test.sh [build-dir]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
"$here/scripts/setup.sh" "$build"
jobs="$(nproc 2>/dev/null || echo 2)"
ctest --test-dir "$build" --output-on-failure -j "$jobs"
bash "$here/scripts/fuzz.sh" 20 "$(dirname "$build")/build-fuzz"
PARABENCH_BUILD="$build" bash "$here/studies/run.sh" quick --cores "$jobs"
/usr/bin/python3 "$here/studies/check_results.py" quick
