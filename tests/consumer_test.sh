#!/usr/bin/env bash
# Installs the build in BUILD into a fresh prefix (cmake --install), then configures, builds and
# runs the downstream project tests/consumer against it: find_package(parabench), a scene built in
# code, one integrator, the answer checked (exit 0 only if all of that works).
#   usage: tests/consumer_test.sh BUILD WORK
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$1"
work="$2"
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
# What a consumer sees: namespaced headers, the package files, the libraries, parabench.
for f in include/para/integrators/newmark.hpp include/para/problems/cross.hpp include/para/fe/structural_model.hpp \
         include/para/params.hpp lib/cmake/parabench/parabenchConfig.cmake bin/parabench; do
  [ -e "$work/prefix/$f" ] || { echo "consumer: $f was not installed" >&2; exit 1; }
done
"$work/prefix/bin/parabench" --version
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >"$work/configure.log"
cmake --build "$work/build" >"$work/build.log" 2>&1 || { cat "$work/build.log" >&2; exit 1; }
"$work/build/pendulum_consumer"
