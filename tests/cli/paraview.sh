#!/usr/bin/env bash
# A real client on a run's output: ParaView (pvpython on an Xvfb display) opens snapshots.xmf and
# fields_mean.xmf with each of its XDMF readers, compares what it loads with the HDF5 files,
# and renders the particles and the averaged field off-screen (tests/cli/paraview_check.py).
# h5dump shows every file's self-description. run/test installs ParaView, xvfb and hdf5-tools.
# usage: paraview.sh ISPH SOURCE_DIR
set -euo pipefail
isph=$1 src=$2
work=$(mktemp -d)
xvfb_pid=""
trap '[ -z "$xvfb_pid" ] || kill "$xvfb_pid" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
for tool in pvpython Xvfb h5dump; do
  command -v "$tool" >/dev/null || fail "$tool is missing (run/test installs it: run/setup --test-tools)"
done
run="$work/run"
OMP_NUM_THREADS=2 "$isph" "$src/input/circle_re20.nml" time.t_end=0.6 output.snapshot_interval=0.2 \
  sampling.interval=0.05 output.directory="$run" >"$work/log" 2>&1 || { cat "$work/log"; fail "isph failed"; }
[ "$(ls "$run"/snap_*.h5 | wc -l)" -eq 4 ] || fail "expected 4 snapshots"

# Every file says what it is, which code wrote it and with which parameters; every dataset
# has units and a meaning.
for f in snap_000001.h5 restart.h5 fields_mean.h5; do
  attrs=$(h5dump -A "$run/$f")
  for a in format format_version code_version case parameters; do
    grep -q "ATTRIBUTE \"$a\"" <<<"$attrs" || fail "$f: no root attribute '$a'"
  done
  grep -qF "$(sed -n 1p "$run/parameters.nml")" <<<"$attrs" || fail "$f: parameters attribute is not parameters.nml"
  datasets=$(grep -cE '^ +DATASET "' <<<"$attrs")
  [ "$datasets" -gt 3 ] || fail "$f: h5dump lists no datasets"
  [ "$(grep -c 'ATTRIBUTE "units"' <<<"$attrs")" -eq "$datasets" ] || fail "$f: a dataset without units"
  [ "$(grep -c 'ATTRIBUTE "meaning"' <<<"$attrs")" -ge "$datasets" ] || fail "$f: a dataset without a meaning"
done
h5dump -A -d kind "$run/snap_000001.h5" | grep -q '0 fluid, 1 edge' || fail "kind codes not named"

# Xvfb chooses a free display itself and names it once it accepts clients (-displayfd):
# xvfb-run -a guesses one from the lock files in /tmp and then waits on a server that may not
# have started (a display in use where no lock file shows it), and pvpython aborts.
Xvfb -displayfd 3 -screen 0 1280x1024x24 -nolisten tcp 3>"$work/display" 2>"$work/xvfb.err" &
xvfb_pid=$!
for _ in $(seq 300); do
  [ -s "$work/display" ] && break
  kill -0 "$xvfb_pid" 2>/dev/null || { cat "$work/xvfb.err"; fail "Xvfb did not start"; }
  sleep 0.1
done
[ -s "$work/display" ] || { cat "$work/xvfb.err"; fail "Xvfb named no display within 30 s"; }
rc=0
DISPLAY=":$(head -n1 "$work/display")" pvpython "$src/tests/cli/paraview_check.py" "$run" \
  >"$work/check.out" 2>"$work/check.err" || rc=$?
[ $rc -eq 0 ] || { cat "$work/check.out" "$work/check.err" "$work/xvfb.err"; fail "paraview_check.py (exit $rc)"; }
grep '^FAIL' "$work/check.out" && fail "paraview_check.py reported failures"
grep -q '^paraview_check: 0 failure' "$work/check.out" || { cat "$work/check.out"; fail "paraview_check.py did not finish"; }
echo "ParaView: $(grep -c '^ok' "$work/check.out") checks passed"
