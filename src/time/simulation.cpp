#include "time/simulation.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <tuple>

#include "geometry/channel.hpp"
#include "io/output.hpp"
#include "io/run_summary.hpp"
#include "util/stop_request.hpp"

namespace isph {

namespace {
SamplingGrid sampling_grid(const Parameters& p, const DomainBox& box) {
  const double spacing = p.sampling.spacing > 0 ? p.sampling.spacing : p.geometry.dr;
  const double half = 0.5 * p.geometry.channel_height;
  return make_sampling_grid(spacing, std::max(p.sampling.x_min, box.x_min),
                            std::min(p.sampling.x_max, box.x_min + box.length_x * (1 - 1e-12)),
                            -half, half);
}

std::optional<RestartState> read_restart_if_any(const Parameters& p) {
  if (p.restart.file.empty()) return std::nullopt;
  try {
    return read_restart(p.restart.file);
  } catch (const std::runtime_error& e) {
    p.reject("restart.file", e.what());  // missing, not HDF5, or of another format version
  }
}

double peak_memory_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// What the progress line can say of the time left: the time to t_end at the leg's mean rate,
// which the steady stop may cut short (its test needs two windows before it can say more).
std::string time_left_text(double to_t_end, bool steady_stop, const SteadyStateDetector& steady) {
  std::ostringstream out;
  out << std::setprecision(2);
  if (!steady_stop) {
    out << "eta " << format_seconds(to_t_end);
    return out.str();
  }
  out << "to t_end " << format_seconds(to_t_end) << ", or less at the steady stop (";
  if (const auto d = steady.latest_changes())
    out << "windows differ by " << d->largest() << ", stops at " << steady.tolerance() << ")";
  else
    out << "first test at t = " << steady.first_test_time() << ")";
  return out.str();
}

const char* end_name(RunEnd end) {
  switch (end) {
    case RunEnd::steady: return "steady";
    case RunEnd::t_end: return "t_end";
    case RunEnd::wall_limit: return "wall_limit";
    case RunEnd::stop_signal: return "stop_signal";
    case RunEnd::max_steps: return "max_steps";
    case RunEnd::failed: return "failed";
  }
  return "failed";
}
}  // namespace

Simulation::Simulation(const Parameters& params, MPI_Comm comm)
    : params_(params),
      restart_(read_restart_if_any(params)),
      integrator_(params, comm, restart_ ? &*restart_ : nullptr, &initial_field_),
      steady_(params.steady.window, params.steady.tolerance, params.steady.t_min,
              params.physics.bulk_velocity),
      sampler_(params.sampling, integrator_.channel().box,
               sampling_grid(params, integrator_.channel().box), params.scheme.kernel) {
  if (restart_) {
    schedule_ = restart_->schedule;
    steady_.restore(restart_->steady_history);
    sampler_.restore(restart_->sampling_blocks);
    restart_.reset();  // its particles are the integrator's now
  } else {
    schedule_.next_snapshot_time = 0;
    schedule_.next_restart_time = params.output.restart_interval;
  }
}

double Simulation::wall_seconds_so_far() const {
  return schedule_.wall_seconds + (leg_start_wtime_ < 0 ? 0 : omp_get_wtime() - leg_start_wtime_);
}

RestartState Simulation::checkpoint() {
  // One rank: the restart carries the replay start and the run goes on undisturbed. Several
  // ranks: both this run and a continuation build a fresh hierarchy at the next step (the
  // continuation's particle order per rank is not this run's, so it agrees to round-off).
  if (integrator_.decomposition().distributed()) integrator_.forget_solver_history();
  return restart_state();
}

RestartState Simulation::restart_state() {
  RestartState st;
  st.particles = integrator_.decomposition().gather(integrator_.particles());
  st.step_state = integrator_.state();
  if (!integrator_.decomposition().distributed()) st.replay = integrator_.replay_start();
  st.schedule = schedule_;
  st.schedule.wall_seconds = wall_seconds_so_far();
  st.steady_history = steady_.samples();
  st.sampling_blocks = sampler_.blocks();
  return st;
}

void Simulation::sample_fields() {
  // Rank 0 holds the sampler (the gathered particles); it decides for all.
  DomainDecomposition& d = integrator_.decomposition();
  const bool root = d.rank() == 0;
  if (!d.any(root && sampler_.due(time()))) return;
  ScopedStage timer(integrator_.stage_times(), Stage::io);
  const ParticleStore& all = d.gather(integrator_.particles());
  if (root) sampler_.sample(all, time());
}

bool Simulation::snapshot_due() const {
  const double every = params_.output.snapshot_interval;
  return every > 0 && time() >= schedule_.next_snapshot_time - 1e-9 * every;
}

std::optional<RunEnd> Simulation::end_condition(double elapsed, std::string& reason) {
  const DomainDecomposition& d = integrator_.decomposition();
  if (params_.steady.enabled && steady_.steady(&reason)) return RunEnd::steady;
  // The slowest rank's clock decides, so that every rank leaves the loop after the same step.
  if (params_.time.wall_limit > 0 && d.max(elapsed) >= params_.time.wall_limit) {
    reason = "reached wall_limit = " + format_seconds(params_.time.wall_limit);
    return RunEnd::wall_limit;
  }
  // A signal reaches the ranks at different steps (or one rank only); the reduction makes
  // them all stop after this one.
  if (const int signal_number = static_cast<int>(d.max(stop_signal()))) {
    reason = std::string("stopped by ") + signal_name(signal_number);
    return RunEnd::stop_signal;
  }
  return std::nullopt;
}

int Simulation::run() {
  // Rank 0 writes every file and line; the others send it their particles when it does.
  RunOutput out(params_, integrator_.decomposition().rank() == 0, {step_count(), schedule_.snapshot_index});
  try {
    return run_into(out);
  } catch (const std::exception& e) {
    out.record_failure(e.what());  // best effort: the disk may be what failed
    throw;
  }
}

int Simulation::run_into(RunOutput& out) {
  DomainDecomposition& d = integrator_.decomposition();
  StageTimes& times = integrator_.stage_times();
  const bool root = d.rank() == 0;
  if (root) {
    print_particle_counts(std::cout, params_, integrator_.global_count(Kind::fluid),
                          integrator_.global_count(Kind::edge), integrator_.global_count(Kind::dummy));
    if (d.distributed()) {
      std::cout << "ranks: " << d.ranks() << " slabs along x, cuts at";
      for (int r = 1; r < d.ranks(); ++r) std::cout << " " << d.slab(r).first;
      std::cout << "\n";
    }
    if (integrator_.replayed_steps() > 0)
      std::cout << "restart: replayed " << integrator_.replayed_steps()
                << " steps from the step that built the AMG hierarchy (continues bit for bit)\n";
    if (initial_field_)
      std::cout << "initial field: " << initial_field_->source << " (t = " << initial_field_->source_time
                << ", dr = " << initial_field_->source_dr << ") interpolated to "
                << initial_field_->interpolated << " fluid particles, " << initial_field_->at_rest
                << " outside its fluid start at rest\n";
    std::cout << "output: " << out.directory() << std::endl;
  }
  const double start = omp_get_wtime(), t_start = time();
  leg_start_wtime_ = start;
  first_step_ = step_count();
  double next_progress = start + params_.output.progress_interval;
  auto write_snapshot_if_due = [&] {
    if (!snapshot_due()) return;
    ScopedStage timer(times, Stage::io);
    out.snapshot(d.gather(particles()), time(), schedule_.snapshot_index++);
    const double every = params_.output.snapshot_interval;
    while (schedule_.next_snapshot_time <= time() + 1e-9 * every) schedule_.next_snapshot_time += every;
  };
  if (params_.restart.file.empty()) write_snapshot_if_due();

  RunEnd end = RunEnd::t_end;
  std::string reason = "reached t_end = " + std::to_string(params_.time.t_end);
  while (time() < params_.time.t_end * (1 - 1e-12)) {
    if (params_.time.max_steps > 0 && step_count() - first_step_ >= params_.time.max_steps) {
      end = RunEnd::max_steps;
      reason = "reached max_steps = " + std::to_string(params_.time.max_steps);
      break;
    }
    if (auto problem = step()) {
      if (root)
        std::cerr << "isph: error: " << *problem << "\nisph: the last good state (t = " << time()
                  << ", step " << step_count() << ") is in " << out.directory()
                  << "/restart_last_good.h5; no further output was written" << std::endl;
      out.restart(restart_state(), "restart_last_good.h5");
      out.finish("failed: " + *problem, "end = failed\n");
      return 3;
    }
    sample_fields();
    const StepReport& r = last_step();
    const WallForce& c = r.body_coefficients;
    steady_.add({time(), c.x(), c.y(), r.bulk_velocity, r.body_force});
    const double elapsed = omp_get_wtime() - start;
    if (step_count() % params_.output.force_interval == 0) {
      ScopedStage timer(times, Stage::io);
      ForceRow row{step_count(), time(), r.dt, c.x(), c.y(), c.pressure_x, c.viscous_x, c.pressure_y,
                   c.viscous_y, r.body_force, r.bulk_velocity, r.max_speed, r.ppe.iterations,
                   r.ppe.relative_residual, schedule_.wall_seconds + elapsed,
                   r.surface_coefficients.x(), r.surface_coefficients.y(), r.surface_coefficients.viscous_x,
                   r.surface_coefficients.viscous_y, 0, 0, 0, 0};
      if (params_.output.momentum_budget) {
        row.drive_x = r.drive_x;
        row.body_x = r.body.x();
        row.plates_x = r.plates.x();
        row.budget_residual = (row.drive_x - row.body_x - row.plates_x) / row.drive_x;
      }
      out.force_row(row);
    }
    if (r.quality.measured) {
      ScopedStage timer(times, Stage::io);
      const QualityReport& q = r.quality;
      std::vector<double> values = {q.kernel_sum_min, q.kernel_sum_max, q.kernel_sum_rms,
                                    q.min_spacing,    q.divergence_rms, q.divergence_max};
      for (const GroupQuality* g : graded_groups(q))
        values.insert(values.end(), {g->fluid, g->kernel_sum_min, g->kernel_sum_max, g->kernel_sum_rms, g->divergence_rms});
      if (!q.levels.empty())
        values.insert(values.end(), {q.waiting_merges, q.closest_x, q.closest_y, q.closest_id_a, q.closest_id_b,
                                     q.closest_level_a, q.closest_level_b});
      out.quality_row(step_count(), time(), values);
    }
    write_snapshot_if_due();
    if (params_.output.restart_interval > 0 && time() >= schedule_.next_restart_time) {
      ScopedStage timer(times, Stage::io);
      schedule_.next_restart_time += params_.output.restart_interval;
      out.restart(checkpoint());
      if (sampler_.enabled() && root) out.averaged_fields(sampler_.grid(), sampler_.average());
    }
    if (root && omp_get_wtime() >= next_progress) {
      next_progress += params_.output.progress_interval;
      const double to_t_end = (params_.time.t_end - time()) / std::max(time() - t_start, 1e-300) * elapsed;
      std::cerr << std::setprecision(4) << "t " << time() << "/" << params_.time.t_end << " step "
                << step_count() << " dt " << r.dt << " Cd " << c.x() << " Cl " << c.y() << " ppe "
                << r.ppe.iterations << " elapsed " << format_seconds(elapsed) << " "
                << time_left_text(to_t_end, params_.steady.enabled, steady_) << std::endl;
    }
    if (const auto stop = end_condition(elapsed, reason)) {
      end = *stop;
      break;
    }
  }

  {
    ScopedStage timer(times, Stage::io);
    out.restart(checkpoint());
    if (sampler_.enabled() && root) out.averaged_fields(sampler_.grid(), sampler_.average());
  }
  // What the solver's own arrays hold (all ranks); the rest of the peak is hypre's matrices
  // and AMG hierarchy, MPI and the libraries, and the per-particle work arrays of the step.
  const double mib = 1.0 / (1024.0 * 1024.0);
  RunSummary s;
  s.end = end_name(end);
  s.reason = reason;
  s.t = time();
  s.steps = step_count() - first_step_;
  s.total_steps = step_count();
  s.fluid = integrator_.global_count(Kind::fluid);
  s.edge = integrator_.global_count(Kind::edge);
  s.dummy = integrator_.global_count(Kind::dummy);
  s.fluid_per_level = integrator_.fluid_per_level();
  s.window_mean = steady_.latest_window_mean();
  std::tie(s.window_t_first, s.window_t_last) = steady_.latest_window_span();
  s.window = params_.steady.window;
  s.coefficients = last_step().body_coefficients;
  s.body_force = last_step().body_force;
  s.bulk_velocity = last_step().bulk_velocity;
  s.wall_seconds = d.max(omp_get_wtime() - start);
  s.total_wall_seconds = schedule_.wall_seconds + s.wall_seconds;
  s.ranks = d.ranks();
  s.threads = omp_get_max_threads();
  const auto& offsets = integrator_.neighbours().offset;
  const double owned = static_cast<double>(d.owned()), pairs = offsets.empty() ? 0.0 : static_cast<double>(offsets.back());
  s.rank_particles_max_over_mean = d.max(owned) / std::max(d.sum(owned) / d.ranks(), 1.0);
  s.rank_pairs_max_over_mean = d.max(pairs) / std::max(d.sum(pairs) / d.ranks(), 1.0);
  s.slab_recuts = integrator_.slab_recuts();
  s.absorbed_strays = integrator_.absorbed_strays();
  s.peak_memory_mib = d.sum(peak_memory_mib());
  s.particles_mib = d.sum(mib * static_cast<double>(integrator_.particle_bytes()));
  s.neighbours_mib = d.sum(mib * static_cast<double>(integrator_.neighbour_bytes()));
  s.ppe_arrays_mib = d.sum(mib * static_cast<double>(integrator_.ppe_bytes()));
  for (int k = 0; k < static_cast<int>(Stage::count); ++k) s.stage_seconds.seconds[k] = d.max(times.seconds[k]);
  out.finish("completed: " + reason, format_summary(s));
  if (root) print_closing_lines(std::cout, s);
  return 0;
}

}  // namespace isph
