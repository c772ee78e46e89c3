#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The fault battery: what a user and an unlucky cluster do to ringfrag, with real faults rather
# than the test hooks of the C++ suite (tests/README.md, "faults/"):
#   - a disk that fills up (a tmpfs with a few sizes of room left) under every command that writes:
#     status 1 and one line naming the file and "No space left on device", never a crash; no
#     temporary left; every file under a final name complete (JSON parses, HDF5 opens, a PNG ends
#     with IEND); and once there is room, the same command completes (a campaign resumes);
#   - a signal to the ranks of an MPI launch (as a batch system sends it): status 130 and one
#     line for the whole launch, with SIGTERM and with SIGINT; a DEM run under mpirun refused.
# Each case prints "ok NAME" or "FAIL NAME: why"; the script exits 1 if one failed, 77 (skipped)
# if it cannot mount a tmpfs and has no mpirun (not root, or a container without the right).
# Usage: fault_battery.sh RINGFRAG [PYTHON]
set -uo pipefail
ringfrag="$1"
python="${2:-/usr/bin/python3}"
work="$(mktemp -d /tmp/ringfrag-faults.XXXXXX)"
mnt="$work/disk"
mkdir -p "$mnt"
failures=0
ran=0
outcome=""
cleanup() {
  mountpoint -q "$mnt" && umount "$mnt"
  rm -rf "$work"
}
trap cleanup EXIT

ok() {
  echo "ok $1"
  ran=$((ran + 1))
}
fail() {
  echo "FAIL $1: $2"
  failures=$((failures + 1))
  ran=$((ran + 1))
}

# Every file under a final name under $1 is complete; prints the first one that is not.
incomplete_file() {
  "$python" - "$1" <<'EOF'
import json, os, sys
import h5py
for root, dirs, files in os.walk(sys.argv[1]):
    for name in files:
        path = os.path.join(root, name)
        try:
            if name.endswith(".json"):
                with open(path) as f:
                    json.load(f)
            elif name.endswith(".jsonl"):
                with open(path) as f:
                    for line in f:
                        json.loads(line)
            elif name.endswith(".h5"):
                with h5py.File(path, "r") as f:
                    f.visititems(lambda n, o: o[()] if isinstance(o, h5py.Dataset) else None)
            elif name.endswith(".png"):
                with open(path, "rb") as f:
                    data = f.read()
                if not data.endswith(b"IEND\xaeB`\x82"):
                    raise ValueError("no IEND chunk")
        except Exception as e:  # any failure to read is the finding
            print(f"{path}: {e}")
            sys.exit(0)
EOF
}

# The commands that write a directory, each small enough to take a second or two, writing into
# OUT on the small disk; and the room left for each on that disk, in kB (a few sizes each, from
# "nothing fits" to "the last file does not").
small_sweep="--set ring.R=8 --set ring.thickness=0.3 --set run.t_max=2 --set sweep.thicknesses=[0.3] --set sweep.strain_rates=[0.05,0.5] --set sweep.realizations=2 --set sweep.workers=1"
declare -A commands=(
  [mesh]="mesh --set ring.R=40 --set ring.thickness=0.2 --out OUT"
  [dem]="dem --set ring.R=20 --set ring.thickness=0.2 --set run.t_max=3 --set run.t_min=0 --set run.snapshots=3 --out OUT"
  [sweep]="sweep $small_sweep --out OUT"
  [analyze]="analyze OUT"
  [plot]="plot OUT"
)
declare -A rooms=(
  [mesh]="50 200 1000" [dem]="50 200 500" [sweep]="20 60 120" [analyze]="8 40 200"
  [plot]="8 40 120" [fem]="50 200 1000"
)
if "$ringfrag" fem --help >/dev/null 2>&1 && ! "$ringfrag" fem --help 2>&1 | grep -q "not in this build"; then
  commands[fem]="fem --set ring.R=12 --set ring.thickness=0.25 --set run.t_max=1 --set run.t_min=0 --set run.snapshots=2 --out OUT"
fi

# What analyze and plot find: a complete campaign, less what they write.
prepare() {
  local name="$1" out="$2"
  case "$name" in
    analyze)
      cp -r "$work/campaign" "$out"
      rm -rf "$out/tables" "$out/plots" "$out/summary.json"
      ;;
    plot)
      cp -r "$work/campaign" "$out"
      rm -rf "$out/plots"
      ;;
  esac
}

disk_full() {
  local name="$1" room="$2" case="disk_full_${1}_${2}k"
  mount -t tmpfs -o size=256m tmpfs "$mnt" || { fail "$case" "cannot mount"; return; }
  local out="$mnt/out" log="$work/log" status=0
  prepare "$name" "$out"
  local used
  used=$(du -sk "$mnt" | cut -f1)
  mount -o "remount,size=$((used + room))k" "$mnt"
  local args="${commands[$name]//OUT/$out}"
  # Its own cache, so that a probe's measurement (cached outside the full disk) is the same.
  RINGFRAG_CACHE_DIR="$work/cache" "$ringfrag" $args >"$log" 2>&1 || status=$?
  outcome=$([[ $status -eq 0 ]] && echo "it fitted" || echo "the disk filled, status $status")
  local lines
  lines=$(grep -c "^ringfrag: failed" "$log")
  if [[ $status -eq 0 ]]; then
    : # it fitted: nothing to see but complete files
  elif [[ $status -ne 1 ]]; then
    fail "$case" "status $status (expected 1): $(tail -1 "$log")"
  elif [[ $lines -ne 1 ]] || ! grep -q "No space left on device" "$log"; then
    fail "$case" "not one line naming the full disk: $(tail -3 "$log" | tr '\n' '|')"
  fi
  local leftover
  leftover=$(find "$mnt" -name '*.tmp*' | head -1)
  [[ -n $leftover ]] && fail "$case" "temporary left: $leftover"
  local broken
  broken=$(incomplete_file "$mnt")
  [[ -n $broken ]] && fail "$case" "incomplete file: $broken"
  # Room again: the same command completes (a campaign from where it stopped).
  mount -o remount,size=256m "$mnt"
  status=0
  RINGFRAG_CACHE_DIR="$work/cache" "$ringfrag" $args >"$log" 2>&1 || status=$?
  if [[ $status -ne 0 ]]; then
    fail "$case" "with room again: status $status: $(tail -1 "$log")"
  elif [[ -n $(incomplete_file "$mnt") ]]; then
    fail "$case" "with room again: incomplete file: $(incomplete_file "$mnt")"
  elif [[ $name == sweep || $name == analyze ]] && ! grep -q "4 of 4 runs done" "$log"; then
    fail "$case" "the campaign is not complete: $(tail -1 "$log")"
  fi
  umount "$mnt"
}

can_mount=0
if mount -t tmpfs -o size=64k tmpfs "$mnt" 2>/dev/null; then
  umount "$mnt"
  can_mount=1
fi

if [[ $can_mount -eq 1 ]]; then
  RINGFRAG_CACHE_DIR="$work/cache" "$ringfrag" sweep $small_sweep --out "$work/campaign" \
    >"$work/log" 2>&1 || fail "campaign" "the campaign for analyze and plot: $(tail -1 "$work/log")"
  for name in mesh dem fem sweep analyze plot; do
    [[ -n ${commands[$name]:-} ]] || continue
    for room in ${rooms[$name]}; do
      before=$failures
      disk_full "$name" "$room"
      [[ $failures -eq $before ]] && ok "disk_full_${name}_${room}k ($outcome)"
    done
  done
else
  echo "skip disk_full_*: cannot mount a tmpfs here (needs root and the right to mount)"
fi

# A signal to every rank of an MPI launch (a FEM run, the method that spreads one run over the
# ranks): one line for the launch, status 130 from mpirun.
# With a ring of R = 250 the signal lands in the meshing, which cannot poll: the grace period ends
# every rank, and only rank 0 says so (each rank used to print the line).
mpi_signal() {
  local signal="$1" case="mpi_signal_to_ranks_$1${2:+_$2}" log="$work/mpi.log" status=0
  local radius=30
  [[ ${2:-} == meshing ]] && radius=250
  mpirun --oversubscribe --allow-run-as-root -np 2 "$ringfrag" fem --set ring.R=$radius \
    --set ring.thickness=0.3 --set run.t_max=50 --out "$work/mpi_$signal${2:-}" >"$log" 2>&1 &
  local launcher=$!
  # The ranks: mpirun's children (each a `ringfrag` that became the program), once both run.
  local ranks="" k
  for k in $(seq 1 200); do
    ranks=$(pgrep -P "$launcher" | tr '\n' ' ')
    [[ $(wc -w <<<"$ranks") -ge 2 ]] && break
    sleep 0.05
  done
  if [[ $(wc -w <<<"$ranks") -lt 2 ]]; then
    kill -KILL "$launcher" 2>/dev/null
    wait "$launcher" 2>/dev/null
    fail "$case" "the two ranks were not found"
    return
  fi
  sleep 2.5 # into the set-up (the meshing) or the run: either way one line and 130
  kill "-$signal" $ranks 2>/dev/null
  wait "$launcher" || status=$?
  local lines
  lines=$(grep -c "^ringfrag" "$log")
  if [[ $status -ne 130 ]]; then
    fail "$case" "mpirun ended with $status (expected 130): $(grep "^ringfrag" "$log" | tr '\n' '|')"
  elif [[ $lines -ne 1 ]] || ! grep -q "^ringfrag: interrupted" "$log"; then
    fail "$case" "not one line saying 'interrupted': $(grep "^ringfrag" "$log" | tr '\n' '|')"
  else
    ok "$case"
  fi
}

# A DEM run under mpirun -np 2: every rank used to do the whole run and write the same
# checkpoint (a stop then failed with "cannot write …/checkpoint.h5"); it is refused up front.
mpi_dem_refused() {
  local case="mpi_dem_run_refused" log="$work/mpi_dem.log" status=0
  mpirun --oversubscribe --allow-run-as-root -np 2 "$ringfrag" dem --set ring.R=8 \
    --set ring.thickness=0.3 --out "$work/mpi_dem" >"$log" 2>&1 || status=$?
  if [[ $status -ne 2 ]]; then
    fail "$case" "mpirun ended with $status (expected 2): $(grep "^ringfrag" "$log" | tr '\n' '|')"
  elif [[ $(grep -c "^ringfrag: error: dem: one dem run does not spread" "$log") -ne 1 ]]; then
    fail "$case" "not one line naming dem: $(grep "^ringfrag" "$log" | tr '\n' '|')"
  elif [[ -e $work/mpi_dem ]]; then
    fail "$case" "the refused run made its directory"
  else
    ok "$case"
  fi
}

if command -v mpirun >/dev/null 2>&1; then
  mpi_dem_refused
  if [[ -n ${commands[fem]:-} ]]; then
    mpi_signal TERM
    mpi_signal INT
    mpi_signal TERM meshing
  fi
else
  echo "skip mpi_*: no mpirun"
fi

echo "fault battery: $ran cases, $failures failed"
[[ $ran -eq 0 ]] && exit 77
[[ $failures -eq 0 ]]
