// HDF5 files of the run: snapshots (positions, velocity, pressure, kind, id, time) that the
// XDMF index lets ParaView open as a time series, and restart files holding everything a run
// needs to continue bit for bit.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "diagnostics/field_sampler.hpp"
#include "diagnostics/steady_state.hpp"
#include "particles/particle_store.hpp"

namespace isph {

// The scalars a run carries from step to step, declared once each (type, name, units,
// meaning); the restart file (io/hdf5_io.cpp) and the owners' state follow these lists.
// The integrator's (time/integrator.hpp):
#define ISPH_STEP_SCALARS(X)                                                                 \
  X(double, time, "time", "simulated time")                                                 \
  X(std::int64_t, step, "", "steps taken since t = 0")                                      \
  X(double, body_force, "length/time^2", "F_e of the last step (flow-rate control)")        \
  X(double, max_acceleration, "length/time^2", "max |f| of the last step (Eq. 14)")
// The run control's (time/simulation.hpp):
#define ISPH_SCHEDULE_SCALARS(X)                                                             \
  X(double, next_snapshot_time, "time", "when the next snapshot is due")                    \
  X(std::int64_t, snapshot_index, "", "number of the next snapshot file")                   \
  X(double, next_restart_time, "time", "when the next restart file is due")                 \
  X(double, wall_seconds, "s", "wall-clock seconds of the run up to this state, all legs")

#define ISPH_DECLARE_SCALAR(type, name, units, meaning) type name = 0;
struct StepScalars {
  ISPH_STEP_SCALARS(ISPH_DECLARE_SCALAR)
};
struct ScheduleScalars {
  ISPH_SCHEDULE_SCALARS(ISPH_DECLARE_SCALAR)
};
#undef ISPH_DECLARE_SCALAR

/// Everything that determines the rest of a run besides the parameters.
struct RestartState {
  ParticleStore particles;
  StepScalars step_state;
  ScheduleScalars schedule;
  std::vector<SteadySample> steady_history;
  std::vector<SampleBlock> sampling_blocks;  // sums of the time-averaged fields
};

/// Writes a snapshot file (atomically).
void write_snapshot(const std::string& path, const ParticleStore& particles, double time);

struct SnapshotHeader {
  double time = 0;
  std::size_t particles = 0;
};
/// The time and particle count of a snapshot file; throws std::runtime_error naming the file.
SnapshotHeader read_snapshot_header(const std::string& path);

void write_restart(const std::string& path, const RestartState& state);

/// Writes the time-averaged grid fields (atomically): x (nx), y (ny), u, v, p and count
/// (ny x nx, row = y), samples, t_first, t_last.
void write_averaged_fields(const std::string& path, const SamplingGrid& grid,
                           const AveragedFields& fields);
/// Reads what write_averaged_fields wrote; throws std::runtime_error naming the file.
void read_averaged_fields(const std::string& path, SamplingGrid& grid, AveragedFields& fields);

/// Reads a restart file; throws std::runtime_error naming the file if it is not one.
RestartState read_restart(const std::string& path);

}  // namespace isph
