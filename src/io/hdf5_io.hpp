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

/// Everything that determines the rest of a run besides the parameters.
struct RestartState {
  ParticleStore particles;
  double time = 0;
  std::int64_t step = 0;
  double body_force = 0;         // F_e of the last step
  double max_acceleration = 0;   // max |f| of the last step (Eq. 14)
  double next_snapshot_time = 0;
  std::int64_t snapshot_index = 0;
  double next_restart_time = 0;
  double wall_seconds = 0;  // wall-clock seconds of the run up to this state, over all its legs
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
