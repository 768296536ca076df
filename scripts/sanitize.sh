#!/usr/bin/env bash
# Builds the whole project with AddressSanitizer and UndefinedBehaviorSanitizer in its own folder
# and runs the whole test suite (ctest) on it. Any sanitizer finding aborts its test. Not part of
# CI (a full build takes several minutes on two cores); run it before a release or after changes
# to memory handling.
#   usage: scripts/sanitize.sh [build-dir, default build-sanitize] [compiler, default g++]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build-sanitize}"
cxx="${2:-g++}"
case "$cxx" in clang++*) cc=clang ;; *) cc=gcc ;; esac
jobs="$(nproc 2>/dev/null || echo 2)"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1"

start=$(date +%s)
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build "$build" -j "$jobs"
built=$(date +%s)
echo "sanitize: build took $(( built - start )) s"
# detect_leaks: every test also checks for leaks; halt_on_error: the first finding fails the test.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
ctest --test-dir "$build" --output-on-failure -j "$jobs" || status=$?
echo "sanitize: tests took $(( $(date +%s) - built )) s (exit $status)"
exit $status
