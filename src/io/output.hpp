// The output folder of a run:
//   parameters.nml   every key with its resolved value, and the code version
//   forces.csv       time series (forces.csv.part while the run is going)
//   snap_NNNNNN.h5   snapshots, indexed by snapshots.xmf for ParaView
//   restart.h5       the latest restart state; restart_last_good.h5 after a blow-up
//   fields_mean.h5   time-averaged grid fields (sampling.interval > 0), fields_mean.xmf
//   status.txt       how the run ended; summary.txt the final numbers (key = value)
// A run continued from a restart.h5 in its own output folder continues there: forces.csv and
// quality.csv keep their rows up to the restart's step (rows written after that restart was
// taken, by a leg that went on and was killed or limited, are dropped) and snapshots.xmf keeps
// the snapshots before it, so the folder holds one history as if the run had never stopped.
// Continued into another folder, a run's files there start at the restart.
#pragma once
#include <array>
#include <fstream>
#include <string>
#include <vector>

#include "input/parameters.hpp"
#include "io/hdf5_io.hpp"

namespace isph {

struct ForceRow {
  std::int64_t step;
  double t, dt, cd, cl, cd_p, cd_v, cl_p, cl_v, body_force, bulk_velocity, max_speed;
  int ppe_iterations;
  double ppe_residual, wall_seconds;
  double cd_surface, cl_surface, cd_surface_v, cl_surface_v;  // only with a body
  double drive_x, body_x, plates_x, budget_residual;  // only with output.momentum_budget
};

class RunOutput {
public:
  /// The state a run starts from (a restart file, else step 0): its step and next snapshot index.
  struct Continuation {
    std::int64_t step = 0;
    std::int64_t snapshot_index = 0;
  };
  /// Creates the folder and writes parameters.nml. With `writer` false (MPI ranks other than
  /// 0, whose data reaches rank 0 by gathers) nothing is ever written. Throws
  /// std::runtime_error when a continuation in place finds a history it cannot extend.
  RunOutput(const Parameters& params, bool writer, const Continuation& from);
  /// Whether restart.file lies in output.directory (the run continues its own history).
  static bool continues_in_place(const Parameters& params);
  ~RunOutput();
  void force_row(const ForceRow& row);
  /// One row of quality.csv: kernel_sum_min, kernel_sum_max, kernel_sum_rms, min_spacing,
  /// divergence_rms, divergence_max, and for a graded run fluid, kernel_sum_min, kernel_sum_max,
  /// kernel_sum_rms, divergence_rms of each level and of the interface rows, and the fluid
  /// waiting to merge (QualityReport).
  void quality_row(std::int64_t step, double t, const std::vector<double>& values);
  void snapshot(const ParticleStore& particles, double time, std::int64_t index);
  void restart(const RestartState& state, const std::string& name = "restart.h5");
  void averaged_fields(const SamplingGrid& grid, const AveragedFields& fields);
  /// Writes status.txt "failed: why" after an error ends the run (best effort, never throws);
  /// the histories stay .part files, which a continuation from the last restart extends.
  void record_failure(const std::string& why) noexcept;
  /// Closes forces.csv and writes status.txt and summary.txt.
  void finish(const std::string& status, const std::string& summary);
  const std::string& directory() const { return dir_; }

private:
  void write_xdmf();
  /// Flushes a history file and syncs it to disk.
  void sync_history(std::ofstream& file, const std::string& name);
  /// The rows of the folder's earlier `name` (else name.part) up to step `last_step`.
  std::vector<std::string> earlier_rows(const std::string& name, const std::string& header,
                                        std::int64_t last_step) const;
  /// Opens DIR/name.part with `header` and `rows`; removes an earlier finished DIR/name.
  void start_history(std::ofstream& file, const std::string& name, const std::string& header,
                     const std::vector<std::string>& rows);
  std::string dir_;
  FileDescription about_;  // what every HDF5 file of the run says of itself
  bool writer_;
  bool budget_;
  bool surface_;  // the run has a body: forces.csv carries the true-surface force too
  std::ofstream forces_, quality_;
  struct SnapshotEntry {
    std::string file;
    double time;
    std::size_t particles;
  };
  std::vector<SnapshotEntry> snapshots_;
  bool finished_ = false;
};

}  // namespace isph
