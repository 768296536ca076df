#!/bin/sh
# The XDMF sidecar opened by ParaView's three XDMF readers (tests/xdmf_paraview_check.py).
# usage: xdmf_paraview_check.sh PARABENCH SCENE.json WORKDIR; exit 77 (skipped) without pvbatch
# (Debian: apt-get install paraview python3-paraview).
set -eu
exe=$1 scene=$2 work=$3
command -v pvbatch >/dev/null 2>&1 || { echo "skipped: no pvbatch (apt-get install paraview python3-paraview)"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
"$exe" --scene "$scene" --t-end 0.05 --output-every 0.01 --snapshot-every 1 --out "$work/run.h5" --quiet >/dev/null
exec pvbatch "$(dirname "$0")/xdmf_paraview_check.py" "$work/run.h5" "$work/run.xdmf"
