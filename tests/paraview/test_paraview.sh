#!/bin/sh
# SPDX-License-Identifier: GPL-3.0-or-later
# ParaView opens a DEM and a FEM run.xdmf made here and colours the last step by fragment type
# without any filter (check_run_xdmf.py), rendering a PNG on an Xvfb of its own; then the shipped script
# python/ringfrag/paraview_view.py sets each run up (fragment types as named categories in the
# colours of fragments.png, time in R/v_e), writes a picture and a state, and
# check_paraview_view.py checks what it made, for both time modes and for the state reloaded.
#
# usage: test_paraview.sh RINGFRAG_BINARY WORK_DIR [fem]
#
# Debian's paraview is too heavy for the CI image, so it is not in scripts/debian-packages.txt:
# without pvpython or Xvfb the test exits 77, which ctest reports as skipped.
set -eu
binary=$1
work=$2
methods="dem ${3:-}"
if ! command -v pvpython >/dev/null 2>&1 || ! command -v Xvfb >/dev/null 2>&1; then
  echo "pvpython or Xvfb not found (Debian paraview, xvfb): skipped"
  exit 77
fi
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
script=$here/../../python/ringfrag/paraview_view.py
# One X server for the whole test, started here: from a display number of this process on,
# the first one free; Xvfb writes its number to the -displayfd file only once it accepts
# connections, and with -noreset it does not reset when a pvpython disconnects (a connection
# that comes during a reset is refused: "bad X server connection"). (xvfb-run, one server per call, failed on a busy machine: "bad X server
# connection" three times in a row, and left its servers running.)
display=$((100 + $$ % 800))
xvfb=
for attempt in 1 2 3 4 5 6 7 8; do
  : >"$work/display"
  Xvfb ":$display" -displayfd 3 -screen 0 1024x1024x24 -nolisten tcp -noreset 3>"$work/display" \
    2>"$work/xvfb.log" &
  xvfb=$!
  waited=0
  while [ ! -s "$work/display" ] && kill -0 $xvfb 2>/dev/null && [ $waited -lt 300 ]; do
    sleep 0.1
    waited=$((waited + 1))
  done
  [ -s "$work/display" ] && break
  kill $xvfb 2>/dev/null || :
  xvfb=
  display=$((display + 1))  # taken (its lock or socket exists): the next one
done
if [ -z "$xvfb" ]; then
  echo "Xvfb did not start:"; cat "$work/xvfb.log"; exit 1
fi
trap 'kill $xvfb 2>/dev/null || :' EXIT
DISPLAY=:$(cat "$work/display")
export DISPLAY
# pvpython_run LOG SCRIPT ARGS...: pvpython SCRIPT ARGS on that server. Prints the log (less the
# stack traces' addresses) and fails the test where pvpython failed.
pvpython_run() {
  log=$1
  shift
  status=0
  pvpython "$@" >"$log" 2>&1 || status=$?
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
