#!/usr/bin/env bash
# studies/scheme_screen --wall-limit: a variant run in legs (each stopped by the wall limit and
# continued from its own restart by the same command) reports what one uninterrupted run of it
# reports, number for number (restarts are exact); the call after its end reuses it; and
# --baseline reports another run over the same window only, whatever that run holds after it.
# A short square channel from a state at t = 0.1, too short to shed: this checks the legs, not St.
# One core (taskset), so one rank: a one-rank continuation replays to its restart exactly.
# Usage: scheme_screen_legs.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
fail=0
case_file=$src/input/square_re100.nml
short=geometry.downstream_length=6
timeout 300 "$build/isph" "$case_file" $short time.t_end=0.1 output.snapshot_interval=0 \
  output.directory="$work/start" >"$work/start.log" 2>&1 ||
  { echo "FAIL: the start run exited with $?"; cat "$work/start.log"; exit 1; }
screen() {  # screen OUT [OPTIONS...]: the variant "legs" to t = 0.5, statistics from t = 0.3
  local out=$1; shift
  ISPH_BUILD="$build" timeout 300 taskset -c 0 bash "$src/studies/scheme_screen" "$@" --out "$out" "$case_file" \
    "$work/start/restart.h5" t=0.5/0.3 legs "$short"
}
screen "$work/whole" >"$work/whole.txt" 2>"$work/whole.log" ||
  { echo "FAIL: the uninterrupted screen exited non-zero"; cat "$work/whole.log"; exit 1; }
grep -q "^legs  *t 0.3-0.5 Cd [0-9]" "$work/whole.txt" || { echo "FAIL: no report line"; cat "$work/whole.txt"; exit 1; }
stops=0 calls=0
while [ $calls -lt 60 ]; do
  calls=$((calls + 1))
  screen "$work/legs" --wall-limit 0.3 >"$work/legs.txt" 2>>"$work/legs.log" ||
    { echo "FAIL: call $calls of the screen in legs exited non-zero"; cat "$work/legs.log"; exit 1; }
  grep -q "stopped at its wall limit" "$work/legs.txt" || break
  stops=$((stops + 1))
done
[ $stops -ge 1 ] || { echo "FAIL: the wall limit never stopped a leg"; fail=1; }
grep -q "stopped" "$work/legs.txt" && { echo "FAIL: not ended after $calls calls"; fail=1; }
# The two lines without the wall time per step.
strip() { sed 's/ ms\/step .*//' "$1"; }
[ "$(strip "$work/whole.txt")" = "$(strip "$work/legs.txt")" ] ||
  { echo "FAIL: the legs report differs from the uninterrupted run's:"; cat "$work/whole.txt" "$work/legs.txt"; fail=1; }
# The force history itself, every column but the wall clock's, bit for bit.
history() { awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == "wall_seconds") w = i} {$w = ""; print}' "$1"; }
cmp -s <(history "$work/whole/square_re100_legs/forces.csv") <(history "$work/legs/square_re100_legs/forces.csv") ||
  { echo "FAIL: the legs' forces.csv differs from the uninterrupted run's"; fail=1; }
screen "$work/legs" --wall-limit 0.3 >"$work/again.txt" 2>"$work/again.log"
grep -q ": reusing " "$work/again.log" || { echo "FAIL: the call after the end did not reuse the run"; cat "$work/again.log"; fail=1; }
[ "$(strip "$work/again.txt")" = "$(strip "$work/legs.txt")" ] || { echo "FAIL: the reused report differs"; fail=1; }
# --baseline: the uninterrupted run with rows of another flow appended after t = 0.5 (every
# row after t = 0.3 again, 0.2 later, with twice the drag) reports what the variant reports
# over t = 0.3-0.5; a baseline that ends before t = 0.5 is not reported; with a step span,
# --baseline is refused.
extended="$work/extended"
cp -r "$work/whole/square_re100_legs" "$extended"
/usr/bin/python3 - "$extended/forces.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
names = list(rows[0])
later = [dict(r, t=repr(float(r["t"]) + 0.2), step=str(int(r["step"]) + len(rows)), cd=repr(2 * float(r["cd"])))
         for r in rows if float(r["t"]) > 0.3]
with open(sys.argv[1], "w", newline="") as f:
    w = csv.DictWriter(f, names, lineterminator="\n")
    w.writeheader()
    w.writerows(rows + later)
PY
screen "$work/legs" --wall-limit 0.3 --baseline "$extended" >"$work/baseline.txt" 2>"$work/baseline.log" ||
  { echo "FAIL: the screen with --baseline exited non-zero"; cat "$work/baseline.log"; fail=1; }
unnamed() { grep "^$1 " "$work/baseline.txt" | sed "s/^$1  *//; s/ ms\/step .*//"; }
if [ -z "$(unnamed baseline)" ] || [ "$(unnamed baseline)" != "$(unnamed legs)" ]; then
  echo "FAIL: the baseline over the same window differs from the variant:"; cat "$work/baseline.txt"; fail=1
fi
short_base="$work/short_base"
cp -r "$work/whole/square_re100_legs" "$short_base"
awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == "t") c = i} NR == 1 || $c + 0 < 0.45' \
  "$work/whole/square_re100_legs/forces.csv" >"$short_base/forces.csv"
screen "$work/legs" --wall-limit 0.3 --baseline "$short_base" >"$work/short_base.txt" 2>/dev/null
grep -q "^baseline  *not reported: .*--window-end" "$work/short_base.txt" ||
  { echo "FAIL: a baseline ending before the window's end was reported:"; cat "$work/short_base.txt"; fail=1; }
if ISPH_BUILD="$build" bash "$src/studies/scheme_screen" --baseline "$extended" "$case_file" \
     "$work/start/restart.h5" 10 legs "$short" >/dev/null 2>"$work/steps_base.log"; then
  echo "FAIL: --baseline with a step span was accepted"; fail=1; fi
grep -q "needs a span t=T_END/T_FROM" "$work/steps_base.log" || { echo "FAIL: no message for --baseline with steps"; fail=1; }
[ $fail -eq 0 ] && echo "ok: $stops legs stopped by the wall limit, then $(cat "$work/legs.txt")"
exit $fail
