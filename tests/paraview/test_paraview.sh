#!/bin/sh
# SPDX-License-Identifier: GPL-3.0-or-later
# ParaView opens a DEM and a FEM run.xdmf made here and colours the last step by fragment type
# without any filter (check_run_xdmf.py), rendering a PNG under xvfb-run; then the shipped script
# python/ringfrag/paraview_view.py sets each run up (fragment types as named categories in the
# colours of fragments.png, time in R/v_e), writes a picture and a state, and
# check_paraview_view.py checks what it made, for both time modes and for the state reloaded.
#
# usage: test_paraview.sh RINGFRAG_BINARY WORK_DIR [fem]
#
# Debian's paraview is too heavy for the CI image, so it is not in scripts/debian-packages.txt:
# without pvpython or xvfb-run the test exits 77, which ctest reports as skipped.
set -eu
binary=$1
work=$2
methods="dem ${3:-}"
if ! command -v pvpython >/dev/null 2>&1 || ! command -v xvfb-run >/dev/null 2>&1; then
  echo "pvpython or xvfb-run not found (Debian paraview, xvfb): skipped"
  exit 77
fi
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
script=$here/../../python/ringfrag/paraview_view.py
# pvpython_run LOG SCRIPT ARGS...: pvpython SCRIPT ARGS under an X server of our own, from a
# display number of this process (-a goes on to the next free one); ParaView aborts when its
# connection to a freshly started Xvfb fails ("bad X server connection"), which other servers
# starting at the same time cause: then it is tried again. Prints the log (less the stack
# traces' addresses) and fails the test where pvpython failed.
pvpython_run() {
  log=$1
  shift
  for attempt in 1 2 3; do
    status=0
    xvfb-run -a -n $((100 + $$ % 800)) -s "-screen 0 1024x1024x24" pvpython "$@" >"$log" 2>&1 \
      || status=$?
    grep -q "bad X server connection" "$log" || break
    echo "pvpython could not reach its X server (attempt $attempt)"
  done
  grep -v "^ *[0-9]* *0x" "$log"
  [ "$status" -eq 0 ] || exit 1
}
# A small ring at a rate that breaks it into fragments of several types within a short run.
for method in $methods; do
  "$binary" "$method" --set ring.R=15 --set ring.thickness=0.25 --set load.strain_rate=0.05 \
    --set run.t_max=4 --set run.t_min=1 --set run.quiet_time=0.5 --set run.snapshots=6 \
    --out "$work/$method" >"$work/$method.log" 2>&1 || { cat "$work/$method.log"; exit 1; }
  pvpython_run "$work/$method.pvpython.log" "$here/check_run_xdmf.py" "$work/$method" \
    "$work/$method.png"
  pvpython_run "$work/$method.view.log" "$script" "$work/$method" \
    --screenshot "$work/$method.view.png" --state "$work/$method.pvsm"
  if [ ! -s "$work/$method.view.png" ] || [ ! -s "$work/$method.pvsm" ]; then
    echo "paraview_view.py wrote no picture or state"
    exit 1
  fi
  for mode in normalized physical; do
    pvpython_run "$work/$method.check_view.log" "$here/check_paraview_view.py" "$script" \
      "$work/$method" "$mode"
  done
  pvpython_run "$work/$method.check_view.log" "$here/check_paraview_view.py" "$script" \
    "$work/$method" state "$work/$method.pvsm"
done
echo "pictures: $work/*.png"
