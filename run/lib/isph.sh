# Sourced by the scripts in run/ and studies/ (not run): where the isph build is, how a run is
# launched, and how many cores there are.
#   ISPH_BUILD  a build folder holding isph and postproc/ (default: build/ at the repository
#               root, brought up to date by run/setup; the CI tests pass their own)
# Sets root (the repository) and build.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=${ISPH_BUILD:-$root/build}

all_cores() {  # the machine's cores (nproc alone would follow an exported OMP_NUM_THREADS)
  env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc
}

need_build() {  # isph and the postproc tools in $build: built by run/setup, or given by ISPH_BUILD
  if [ -n "${ISPH_BUILD:-}" ]; then
    [ -x "$build/isph" ] && [ -x "$build/postproc/isph-forces" ] ||
      { echo "ISPH_BUILD=$build holds no isph and postproc/isph-forces (run/setup $build builds them)" >&2; exit 2; }
  else
    "$root/run/setup" "$build" >/dev/null
  fi
}

# launch_isph BINARY RANKS THREADS ARGS...: BINARY with ARGS as RANKS MPI ranks (mpirun only
# for more than one) of THREADS OpenMP threads each. OpenMPI refuses root unless told: these
# machines are containers run as root.
launch_isph() {
  local binary=$1 ranks=$2 threads=$3
  shift 3
  if [ "$ranks" -gt 1 ]; then
    OMP_NUM_THREADS=$threads OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
      mpirun -np "$ranks" --bind-to none "$binary" "$@"
  else
    OMP_NUM_THREADS=$threads "$binary" "$@"
  fi
}
