#!/usr/bin/env bash
# Installs the Debian packages parabench needs (only those missing), then configures and builds
# an optimized tree in build/. Idempotent: quick when everything is present and up to date.
#   usage: scripts/setup.sh [build-dir]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"

packages=(
  cmake g++ make pkg-config git
  clang-format           # the format check (ctest format.clang_format)
  clang libclang-rt-14-dev  # the fuzz targets (scripts/fuzz.sh): clang++ and libFuzzer
  libeigen3-dev          # Eigen 3.4
  libsundials-dev        # SUNDIALS 6.4: IDA, KINSOL, SUNLinSol_KLU
  libsuitesparse-dev     # KLU, UMFPACK, CHOLMOD
  libmumps-seq-dev       # MUMPS, sequential (linear_solver = mumps)
  libopenblas0-serial    # the BLAS of UMFPACK and CHOLMOD (single-threaded: one run per core)
  libgsl-dev             # GSL: reference solutions, special functions
  libhdf5-dev            # HDF5 run files
  libgtest-dev googletest
  libbenchmark-dev       # Google Benchmark
  libsuperlu-dev         # bench/ only: SuperLU, measured against the run's LU solvers
  python3-numpy python3-matplotlib python3-h5py   # studies/ plots (run with /usr/bin/python3)
  python3-yaml snakemake  # the study workflow (studies/Snakefile, studies/run.sh)
  python3-meshio         # the XDMF sidecar test reads it with a real reader
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: root is needed to install Debian packages (run as root or with sudo)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs"
