# Sourced by the run/ and studies/ scripts that run solver cases one after another (not run):
# what a scheme label stands for, whether a run has ended, and running a case or reusing /
# continuing the run already in its folder. Sources run/lib/isph.sh (root, build, launch_isph).
# The caller sets: ranks (MPI ranks), threads (OpenMP threads per rank, default 1), rerun (0/1)
# and limit_keys (keys that bound a leg, e.g. time.wall_limit=S output.restart_interval=T, or
# only report, e.g. output.progress_interval: not part of a run's settings, since they do not
# change the physics).
# shellcheck source=run/lib/isph.sh
source "$(dirname "${BASH_SOURCE[0]}")/isph.sh"

scheme_keys() {  # the namelist keys each scheme label stands for (on top of the case file)
  case "$1" in
    *_cfl*)  # SCHEME_cflC: that scheme at the CFL coefficient C (time.cfl, default 0.2)
      local base=${1%_cfl*} cfl=${1##*_cfl}
      [[ $cfl =~ ^[0-9]*\.?[0-9]+$ ]] || { echo "bad CFL coefficient in scheme '$1'" >&2; return 2; }
      local base_keys; base_keys=$(scheme_keys "$base") || return 2
      echo "$base_keys time.cfl=$cfl" ;;
    *_trapezoidal)  # SCHEME_trapezoidal: that scheme with the trapezoidal particle move
      local base_keys; base_keys=$(scheme_keys "${1%_trapezoidal}") || return 2
      echo "$base_keys scheme.position_update=mean_velocity" ;;
    *_startdiv|*_middiv|*_enddiv)  # SCHEME_startdiv / _middiv / _enddiv: the PPE source on the
      # step's start / midpoint / end positions (scheme.divergence_positions)
      local where=start; [[ $1 == *_middiv ]] && where=midpoint; [[ $1 == *_enddiv ]] && where=end
      local base_keys; base_keys=$(scheme_keys "${1%_*div}") || return 2
      echo "$base_keys scheme.divergence_positions=$where" ;;
    *_nearestdummy|*_footdummy)  # SCHEME_nearestdummy / _footdummy: dummies take the pressure of
      # their nearest edge particle / of their wall foot point (scheme.dummy_pressure_point)
      local point=nearest_edge; [[ $1 == *_footdummy ]] && point=foot_point
      local base_keys; base_keys=$(scheme_keys "${1%_*dummy}") || return 2
      echo "$base_keys scheme.dummy_pressure_point=$point" ;;
    *_mirrorvel|*_zerovel)  # SCHEME_mirrorvel / _zerovel: the viscous term's wall velocity the
      # fluid's mirrored through the wall / zero (scheme.wall_velocity = 'extrapolated' / 'zero')
      local rule=extrapolated; [[ $1 == *_zerovel ]] && rule=zero
      local base_keys; base_keys=$(scheme_keys "${1%_*vel}") || return 2
      echo "$base_keys scheme.wall_velocity=$rule" ;;
    *_midpoint)  # SCHEME_midpoint: that scheme with the explicit midpoint rule in time
      # (scheme.time_integration = 'midpoint')
      local base_keys; base_keys=$(scheme_keys "${1%_midpoint}") || return 2
      echo "$base_keys scheme.time_integration=midpoint" ;;
    *_halfwall)  # SCHEME_halfwall: the walls' first layer half a spacing behind the surfaces,
      # the fluid lattice on the cell centres (geometry.wall_layout = 'half_spacing')
      local base_keys; base_keys=$(scheme_keys "${1%_halfwall}") || return 2
      echo "$base_keys geometry.wall_layout=half_spacing" ;;
    *_visccorr)  # SCHEME_visccorr: the viscous sum corrected for linear and quadratic fields on
      # uniform particle sets too (scheme.viscous_correction = 'always')
      local base_keys; base_keys=$(scheme_keys "${1%_visccorr}") || return 2
      echo "$base_keys scheme.viscous_correction=always" ;;
    shipped) echo "" ;;                         # the case files: difference gradient, Xu shifting, start noise
    lind2012) echo "scheme.shifting=lind2012" ;; # Fickian shifting in place of Xu's
    modern) echo "scheme.scheme=modern" ;;      # the preset (doc/design.md, "The modern scheme")
    *) echo "unknown scheme '$1' (shipped, modern, lind2012, any of them + _trapezoidal, _startdiv, _middiv, _enddiv, _nearestdummy, _footdummy, _mirrorvel, _zerovel, _visccorr, _halfwall or _midpoint, and / or _cflC)" >&2; return 2 ;;
  esac
}

leg_stopped() {  # the run in folder $1 stopped cleanly before its end: a wall limit or a stop
  # signal (src/util/stop_request.hpp) ended the leg; its restart.h5 continues it
  grep -Eq "^completed: (reached wall_limit|stopped by )" "$1/status.txt" 2>/dev/null
}

run_ended() {  # the run in folder $1 has reached its end (not a stopped leg, not killed)
  grep -q "^completed" "$1/status.txt" 2>/dev/null && ! leg_stopped "$1"
}

# run_case LABEL DIR CASE_FILE KEYS [META]: reuses the run in DIR if it ended with the same
# settings (ranks, case file, keys; recorded in DIR/settings.txt); continues it in DIR from its
# restart.h5 if it stopped at a wall limit or a stop signal, or was killed after a restart;
# else runs it afresh.
# META, if given, is written to DIR/label.txt before the run starts (what the caller's table
# needs to know of the run, there even if the run is killed).
# The log is DIR.log (appended to by a continuation). Returns 0 even when the run fails: the
# caller's table reports the run by its status.txt.
run_case() {
  local label=$1 dir=$2 case_file=$3 keys=$4 meta=${5-}
  local settings="ranks=$ranks $case_file $keys" status same=0
  status=$(cat "$dir/status.txt" 2>/dev/null || true)
  [ "$rerun" -eq 0 ] && [ -f "$dir/settings.txt" ] && [ "$(cat "$dir/settings.txt")" = "$settings" ] && same=1
  local launch=(launch_isph "$build/isph" "$ranks" "${threads:-1}" "$root/$case_file")
  local mode=fresh
  if [ $same -eq 1 ] && run_ended "$dir"; then
    mode=reuse
  elif [ $same -eq 1 ] && [ -f "$dir/restart.h5" ] && { [ -z "$status" ] || leg_stopped "$dir"; }; then
    mode=continue
  else
    # settings.txt is written before the run starts, so that a run killed after a restart
    # (its script killed with it) is recognised and continued by the next call.
    rm -rf "$dir" && mkdir -p "$dir" && echo "$settings" >"$dir/settings.txt"
  fi
  [ -z "$meta" ] || echo "$meta" >"$dir/label.txt"
  case $mode in
    reuse) echo "$label: reusing $dir" ;;
    continue)
      echo "$label: continuing $dir from its restart.h5"
      # shellcheck disable=SC2086
      "${launch[@]}" $keys $limit_keys restart.file="$dir/restart.h5" output.directory="$dir" \
        >>"$dir.log" 2>&1 || echo "$label: failed (see $dir.log)" ;;
    fresh)
      echo "$label: running ($settings)"
      # shellcheck disable=SC2086
      "${launch[@]}" $keys $limit_keys output.directory="$dir" >"$dir.log" 2>&1 ||
        echo "$label: failed (see $dir.log)" ;;
  esac
  return 0
}
