#!/usr/bin/env bash
# isph on invalid input: a message naming file, line and key (and no HDF5 error trace); exit
# status 2; no output folder.
set -u
isph=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
fail=0
check() {  # name, expected message piece, isph arguments...
  local name=$1 expected=$2
  shift 2
  "$isph" "$@" output.directory="$work/out_$name" >"$work/stdout" 2>"$work/stderr"
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL $name: exit status $rc, expected 2"; fail=1; fi
  if ! grep -qF -- "$expected" "$work/stderr"; then
    echo "FAIL $name: stderr lacks '$expected':"; cat "$work/stderr"; fail=1
  fi
  if [ -e "$work/out_$name" ]; then echo "FAIL $name: output folder was created"; fail=1; fi
  if grep -q "HDF5-DIAG" "$work/stderr"; then echo "FAIL $name: HDF5's own error trace printed"; fail=1; fi
}
printf '&geometry\n  body = "circle"\n  radius = 2\n/\n' > unknown_key.nml
check unknown_key "unknown_key.nml:3: key 'geometry.radius': unknown key" unknown_key.nml
printf '&geometry\n/\n&mesh\n/\n' > unknown_group.nml
check unknown_group "unknown_group.nml:3: unknown group '&mesh'" unknown_group.nml
printf '&scheme\n  shifting = "lind2012"\n/\n&refinement\n  levels = 1\n  level1_x_min = -1.5\n  level1_x_max = 3.0\n  level1_y_min = -1.5\n  level1_y_max = 0.6\n/\n' > zone.nml
check zone_body "zone.nml:9: key 'refinement.level1_y_max': the body must lie inside the finest zone" zone.nml
check zone_lattice "command line argument 1: key 'refinement.level1_x_min': must lie on the lattice of zone 0" \
  zone.nml refinement.level1_x_min=-1.55 refinement.level1_y_max=1.5
printf '&scheme\n  time_integration = "midpoint"\n  position_update = "mean_velocity"\n/\n' > midpoint_move.nml
check midpoint_move "midpoint_move.nml:3: key 'scheme.position_update': 'mean_velocity' is the Euler step's move" midpoint_move.nml
printf '&scheme\n  time_integration = "midpoint"\n/\n&ppe\n  projection_sweeps = 2\n/\n' > midpoint_sweeps.nml
check midpoint_sweeps "midpoint_sweeps.nml:5: key 'ppe.projection_sweeps': the further projections follow the Euler step" midpoint_sweeps.nml
printf '&time\n  t_end = .true.\n/\n' > wrong_type.nml
check wrong_type "wrong_type.nml:2: key 'time.t_end': expected a real number" wrong_type.nml
printf '&physics\n  reynolds = -20\n/\n' > range.nml
check range "range.nml:2: key 'physics.reynolds': value -20 out of range" range.nml
printf '&scheme\n  kernel = "quintic"\n  h_over_dr = 1.6\n/\n' > inconsistent.nml
check inconsistent "inconsistent.nml:3: key 'scheme.h_over_dr': kernel support" inconsistent.nml
check unreadable "missing.nml: cannot open the input file" missing.nml
printf '&time\n/\n' > ok.nml
check override "command line argument 1: key 'time.cfl': value 5 out of range" ok.nml time.cfl=5
check half_spacing_zero_velocity "command line argument 1: key 'geometry.wall_layout': 'half_spacing' puts the edge particles" \
  ok.nml geometry.wall_layout=half_spacing scheme.scheme=lee2007
# A folder given as the case file; a UTF-8 byte-order mark (read past); a megabyte of a value
# (not echoed whole); a line break inside a string.
check folder_case "is a folder, not a case file" "$work"
printf '\xEF\xBB\xBF&time\n  t_end = -1\n/\n' > bom.nml
check bom "bom.nml:2: key 'time.t_end': value -1 out of range" bom.nml
{ printf '&time\n  cfl = '; head -c 1000000 /dev/zero | tr '\0' 'x'; printf '\n/\n'; } > huge.nml
check huge_value "huge.nml:2: key 'time.cfl': expected a real number, got 'xxx" huge.nml
grep -qF "(1000000 characters)" "$work/stderr" || { echo "FAIL huge_value: the value's length is not given"; fail=1; }
[ "$(wc -c <"$work/stderr")" -lt 400 ] || { echo "FAIL huge_value: the message echoes the value ($(wc -c <"$work/stderr") bytes)"; fail=1; }
check line_break "a control character" ok.nml "output.directory=a
b"
# Geometry rules blame the key that breaks them; spacings must divide the lengths exactly;
# the memory estimate refuses a case too large before anything is allocated.
check huge_dr "key 'geometry.dr': exceeds channel_height" ok.nml geometry.dr=1e9
check inexact_dr "key 'geometry.dr': channel_height must be a whole number of dr" ok.nml geometry.dr=3.3e-6
check short_wake "key 'geometry.downstream_length': the body must lie inside" ok.nml geometry.downstream_length=0.2
check tiny_dr "key 'geometry.dr': the case needs about" ok.nml geometry.dr=1e-4
check memory_limit "key 'geometry.dr': the case needs about" ok.nml run.max_memory=50
# restart.file that is missing, no HDF5 file, or a restart of another format version.
check restart_missing "key 'restart.file': no such file: 'nowhere.h5'" ok.nml restart.file=nowhere.h5
check restart_not_hdf5 "key 'restart.file': ok.nml: not an HDF5 file" ok.nml restart.file=ok.nml
OMP_NUM_THREADS=1 "$isph" ok.nml geometry.downstream_length=3 time.max_steps=2 output.directory="$work/run" >/dev/null 2>&1 ||
  { echo "FAIL: the run that writes a restart failed"; fail=1; }
/usr/bin/python3 - "$work/run/restart.h5" "$work/old_format.h5" <<'PY'
import shutil, sys
import h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "a") as f:
    f.attrs.modify("format_version", 1)
PY
check restart_old_format "key 'restart.file': $work/old_format.h5: restart format 1; this isph reads formats 2 to 3" \
  ok.nml geometry.downstream_length=3 restart.file="$work/old_format.h5"
# A format-2 file (before the refinement level field) still continues: every particle level 0.
/usr/bin/python3 - "$work/run/restart.h5" "$work/format2.h5" <<'PY'
import shutil, sys
import h5py
shutil.copy(sys.argv[1], sys.argv[2])
with h5py.File(sys.argv[2], "a") as f:
    f.attrs.modify("format_version", 2)
    for group in (f, f.get("replay")):
        if group is not None:
            del group["level"]
PY
OMP_NUM_THREADS=1 "$isph" ok.nml geometry.downstream_length=3 time.max_steps=3 restart.file="$work/format2.h5" \
  output.directory="$work/from_format2" >"$work/format2.log" 2>&1 ||
  { echo "FAIL: a format-2 restart did not continue:"; cat "$work/format2.log"; fail=1; }
exit $fail
