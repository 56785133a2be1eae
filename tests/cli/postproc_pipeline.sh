#!/usr/bin/env bash
# Records a small run (circle, Re = 20, a 5 D wake, 1.2 time units with sampled fields), then
# runs the post-processing tools and the Table 1 tool on it and checks what they wrote.
# usage: postproc_pipeline.sh ISPH POSTPROC_BIN_DIR SOURCE_DIR
set -euo pipefail
isph=$1 bin=$2 src=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run="$work/circle_re20"
fail() { echo "FAIL: $*"; exit 1; }

OMP_NUM_THREADS=2 "$isph" "$src/input/circle_re20.nml" geometry.downstream_length=5 \
  time.t_end=1.2 steady.enabled=.false. sampling.interval=0.02 sampling.t_start=0.4 \
  sampling.x_max=5 output.directory="$run" >"$work/log" 2>&1 || { cat "$work/log"; fail "isph failed"; }

"$bin/isph-forces" "$run" --transient 0.4 >"$work/forces.out" || fail "isph-forces failed"
grep -q '^cd_mean = ' "$run/force_stats.txt" || fail "no cd_mean in force_stats.txt"
grep -q '^transient_from = command line' "$run/force_stats.txt" || fail "--transient ignored"
cd=$(grep '^cd_mean = ' "$run/force_stats.txt" | cut -d' ' -f3)
awk -v cd="$cd" 'BEGIN { exit !(cd > 2 && cd < 10) }' || fail "implausible Cd $cd"
[ -s "$run/spectrum.csv" ] || fail "no spectrum.csv"
# 0.8 time units of a steady flow's start: no shedding frequency to report.
verdict=$(sed -n 's/^lift_oscillates = //p' "$run/force_stats.txt")
case "$verdict" in no|too_short) ;; *) fail "lift_oscillates = '$verdict' on a 0.8-unit start-up";; esac
grep -q '^st = nan$' "$run/force_stats.txt" || fail "St reported where the lift does not oscillate for long enough"
grep -q '^lift_peak_st = ' "$run/force_stats.txt" || fail "no lift_peak_st"
# No oscillation, no cycles (force_cycles.csv holds its header only).
[ "$verdict" = yes ] || [ "$verdict" = too_short ] || grep -q '^lift_cycles = 0$' "$run/force_stats.txt" \
  || fail "lift cycles counted where the lift does not oscillate"
[ "$(head -1 "$run/force_cycles.csv")" = "t_start,t_end,period,st,cl_min,cl_max,cl_amplitude,cd_mean" ] \
  || fail "no force_cycles.csv header"

# --window-end: the statistics of the run read up to t = T1 equal those of a copy of the run
# whose forces.csv ends at T1 (T1 the t, column 2, of the row three quarters down the file),
# written to --out, the run's own left as they were.
t1=$(awk -F, -v row="$(( $(wc -l <"$run/forces.csv") * 3 / 4 ))" 'NR == row { print $2 }' "$run/forces.csv")
cut="$work/cut_run"
cp -r "$run" "$cut"
awk -F, -v t1="$t1" 'NR == 1 || $2 + 0 <= t1 + 0' "$run/forces.csv" >"$cut/forces.csv"
"$bin/isph-forces" "$cut" --transient 0.4 >/dev/null || fail "isph-forces failed on the cut copy"
cp "$run/force_stats.txt" "$work/run_stats_before"
"$bin/isph-forces" "$run" --transient 0.4 --window-end "$t1" --out "$work/window" >/dev/null ||
  fail "isph-forces --window-end --out failed"
cmp -s "$run/force_stats.txt" "$work/run_stats_before" || fail "--out wrote into the run's folder"
grep -q '^window_end_from = command line$' "$work/window/force_stats.txt" || fail "--window-end not reported"
grep -v '^window_end_from' "$work/window/force_stats.txt" >"$work/window_stats"
grep -v '^window_end_from' "$cut/force_stats.txt" >"$work/cut_stats"
cmp -s "$work/window_stats" "$work/cut_stats" ||
  { diff "$work/window_stats" "$work/cut_stats"; fail "--window-end differs from the run cut at t = $t1"; }
cmp -s "$work/window/force_cycles.csv" "$cut/force_cycles.csv" || fail "--window-end cycles differ from the cut run's"
if cmp -s "$work/window_stats" <(grep -v '^window_end_from' "$run/force_stats.txt"); then
  fail "--window-end gave the whole run's statistics"; fi
# Bad options: exit 2 (or 1 for a window the run does not hold), a message naming the option, nothing written.
for bad_args in "--transient abc" "--transient -1" "--window-end 0.4x" "--pad two" "--windows 0"; do
  # shellcheck disable=SC2086
  if "$bin/isph-forces" "$run" $bad_args --out "$work/bad_opt" >"$work/bad_opt.out" 2>&1; then
    fail "isph-forces accepted $bad_args"; fi
  grep -q "isph-forces: ${bad_args%% *}" "$work/bad_opt.out" || { cat "$work/bad_opt.out"; fail "no message naming ${bad_args%% *}"; }
done
for bad_args in "--window-end 99" "--transient 0.6 --window-end 0.5"; do
  # shellcheck disable=SC2086
  if "$bin/isph-forces" "$run" $bad_args --out "$work/bad_opt" >"$work/bad_opt.out" 2>&1; then
    fail "isph-forces accepted $bad_args"; fi
  grep -q "isph-forces: error: --window-end" "$work/bad_opt.out" || { cat "$work/bad_opt.out"; fail "no message for $bad_args"; }
done
[ ! -e "$work/bad_opt" ] || fail "isph-forces made its --out folder for bad options"

"$bin/isph-recirculation" "$run" >"$work/recirc.out" || fail "isph-recirculation failed"
grep -q '^reversed_flow = ' "$run/recirculation.txt" || fail "no recirculation result"
[ "$(wc -l <"$run/centreline.csv")" -gt 20 ] || fail "centreline.csv too short"

/usr/bin/python3 "$src/postproc/figures.py" "$run" >"$work/figures.out" || fail "figures.py failed"
for f in axial_velocity velocity_vectors force_history centreline spectrum; do
  [ -s "$run/figures/$f.png" ] || fail "no figure $f.png"
done
/usr/bin/python3 "$src/postproc/figures.py" "$run" --out "$work/journal" --format pdf --no-title \
  >"$work/figures_pdf.out" || fail "figures.py --out --format pdf failed"
for f in axial_velocity velocity_vectors force_history centreline spectrum; do
  head -c 5 "$work/journal/$f.pdf" 2>/dev/null | grep -q '%PDF' || fail "no PDF figure $f.pdf in --out"
done
/usr/bin/python3 "$src/postproc/figures.py" "$run" --out "$work/svg" --format svg >/dev/null || fail "figures.py --format svg failed"
grep -q '<svg' "$work/svg/spectrum.svg" || fail "no SVG figure"
if /usr/bin/python3 "$src/postproc/figures.py" "$run" --format gif >/dev/null 2>&1; then fail "figures.py accepted --format gif"; fi

/usr/bin/python3 "$src/postproc/table1.py" "$work" circle_re20 square_re20 >"$work/table.out" ||
  fail "table1.py failed"
grep -q "^| circle, Re = 20, dr = D/10 | $(printf '%.3f' "$cd") " "$work/table1.md" ||
  { cat "$work/table1.md"; fail "the table does not carry the run's Cd"; }
grep -q "^| square, Re = 20, dr = D/10 | not run " "$work/table1.md" || fail "a missing run is not marked"
[ "$(wc -l <"$work/table1.csv")" -eq 3 ] || fail "table1.csv should have a header and two rows"

# Bad input to the tools: a clear message and a non-zero exit, nothing written.
if "$bin/isph-forces" "$work/nowhere" >"$work/bad.out" 2>&1; then fail "isph-forces accepted a missing run"; fi
grep -q 'isph-forces: error: ' "$work/bad.out" || fail "no error message for a missing run"
if /usr/bin/python3 "$src/postproc/figures.py" "$work/nowhere" >"$work/bad_fig.out" 2>&1; then
  fail "figures.py accepted a missing run"; fi
grep -q 'no parameters.nml' "$work/bad_fig.out" || fail "figures.py: no clear message for a missing run"
[ ! -e "$work/nowhere" ] || fail "figures.py wrote into a missing run folder"
# A NaN row in forces.csv is refused (file, line and column named), not averaged into nan; a
# file without the columns names itself.
bad="$work/nan_run"
cp -r "$run" "$bad"
awk -F, -v OFS=, 'NR == 10 { $4 = "nan" } { print }' "$run/forces.csv" >"$bad/forces.csv"
if "$bin/isph-forces" "$bad" >"$work/nan.out" 2>&1; then fail "isph-forces accepted a NaN row"; fi
grep -qF "$bad/forces.csv:10: column 'cd' is not a finite number: 'nan'" "$work/nan.out" ||
  { cat "$work/nan.out"; fail "no clear message for the NaN row"; }
printf 'a,b\n1,2\n' >"$bad/forces.csv"
if "$bin/isph-forces" "$bad" >"$work/garbage.out" 2>&1; then fail "isph-forces accepted a file without its columns"; fi
grep -qF "$bad/forces.csv: no column 't'" "$work/garbage.out" || { cat "$work/garbage.out"; fail "the missing column does not name the file"; }

# A quote in the output folder's name: parameters.nml holds it doubled and reads back.
quoted="$work/it's a run"
OMP_NUM_THREADS=1 "$isph" "$src/input/circle_re20.nml" geometry.downstream_length=3 time.max_steps=17 \
  steady.enabled=.false. output.directory="$quoted" >"$work/quoted.log" 2>&1 || { cat "$work/quoted.log"; fail "the run into a quoted folder failed"; }
grep -qF "directory              = '$work/it''s a run'" "$quoted/parameters.nml" || fail "the quote is not doubled in parameters.nml"
"$bin/isph-forces" "$quoted" >"$work/quoted.out" 2>&1 || { cat "$work/quoted.out"; fail "isph-forces cannot read the run's parameters.nml"; }
echo "post-processing pipeline OK (Cd = $cd)"
