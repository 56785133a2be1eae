// The ISPH time step of Lee et al. (2007), section 2.1: a projection method (Chorin 1968;
// Cummins & Rudman 1999) with explicit Euler in time. One step is the sequence of stages in
// Simulation::step(), each a member function that implements one equation.
#pragma once
#include <mpi.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boundary/walls.hpp"
#include "diagnostics/field_sampler.hpp"
#include "diagnostics/forces.hpp"
#include "diagnostics/steady_state.hpp"
#include "forcing/flow_rate.hpp"
#include "geometry/channel.hpp"
#include "input/parameters.hpp"
#include "io/hdf5_io.hpp"
#include "parallel/domain_decomposition.hpp"
#include "particles/cell_list.hpp"
#include "pressure/ppe_solver.hpp"
#include "sph/operators.hpp"
#include "sph/shifting.hpp"
#include "time/initial_field.hpp"
#include "util/stage_timer.hpp"

namespace isph {

/// What one step measured (the forces are those of the fluid on the body).
/// Distribution quality and divergence error (diagnostics/quality.hpp), when measured.
struct QualityReport {
  bool measured = false;
  double kernel_sum_min = 0, kernel_sum_max = 0, kernel_sum_rms = 0;  // rms deviation from the mean
  double min_spacing = 0;                     // over dr
  double divergence_rms = 0, divergence_max = 0;  // |div u| h / U0
};

struct StepReport {
  double t = 0, dt = 0;
  WallForce body, plates;        // integrator's pair forces (pressure level as solved)
  WallForce body_coefficients;   // Cd / Cl parts: level-free pressure, 2 F / (rho U0^2 D)
  double body_force = 0;         // F_e [length/time^2]
  double bulk_velocity = 0;      // U_b = Q/H after the step
  double max_speed = 0;
  SolveStats ppe;
  QualityReport quality;
};

/// How a run ended.
enum class RunEnd { t_end, steady, max_steps, wall_limit, stop_signal, failed };

class Simulation {
public:
  Simulation(const Parameters& params, MPI_Comm comm);
  ~Simulation();

  /// Integrates to t_end, the steady stop or max_steps, writing output. Returns the exit code.
  int run();

  /// Advances one step; on a blow-up restores the state before the step and returns a message.
  std::optional<std::string> step();

  /// This rank's particles: the owned ones first, then ghosts (parallel/domain_decomposition.hpp).
  const ParticleStore& particles() const { return particles_; }
  ParticleStore& particles() { return particles_; }
  const DomainDecomposition& decomposition() const { return decomposition_; }
  const NeighbourList& neighbours() const { return neighbours_; }
  const StepReport& last_step() const { return report_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return step_; }
  const Channel& channel() const { return channel_; }
  const StageTimes& stage_times() const { return times_; }
  /// The time-averaged grid fields (sampling group of the namelist).
  const FieldSampler& sampler() const { return sampler_; }
  /// Takes a sample of the averaged fields if one is due at the present time.
  void sample_fields();
  /// Force on the body with the pressure level measured from its mean edge pressure (summed
  /// over the ranks).
  WallForce level_free_body_force() const;
  /// The state as it stands (restart_last_good.h5 after a blow-up), gathered on rank 0 (the
  /// other ranks get the scalars and no particles). Collective over the ranks.
  RestartState restart_state();
  /// The state to write as a restart file. It also drops what the pressure solver carries
  /// between steps (AMG hierarchy, warm starts of the compatibility solve), so that the run
  /// goes on exactly as a run started from this file will.
  RestartState checkpoint();

private:
  // Stages of the step, in order.
  void exchange_halo();     // migration (with a new PPE numbering), sort, ghosts from other ranks
  void find_neighbours();   // cell list, pairs, grad W (Eq. 2), renormalisation, wall stencil
  void choose_time_step();  // Eq. 14: CFL, force and viscous limits
  void predict_velocity();  // Eq. 5 with F_e from the constant flow rate (section 3.1)
  // The velocities the viscous term sees this step: the particles' own, or with the wall
  // particles' values from scheme.wall_velocity (set in predict_velocity).
  const std::vector<double>& viscous_u() const { return wall_velocity_->computes() ? viscous_u_ : particles_.u; }
  const std::vector<double>& viscous_v() const { return wall_velocity_->computes() ? viscous_v_ : particles_.v; }
  void assemble_pressure(); // Eq. 7 with the divergence of Eq. 11 and Laplacian of Eq. 13
  void solve_pressure();    // BiCGSTAB + BoomerAMG; dummies from their edge particle (2.3)
  void measure_forces();    // force of the fluid on the body and plates (pairs of Eqs. 10, 12)
  void correct_velocity();  // Eq. 8 with the pressure gradient of Eq. 10
  void measure_quality();   // kernel-sum spread, spacing, div u^(n+1) (Eq. 11) when due
  void move_particles();    // Eq. 9 (or its trapezoidal form), periodic wrap in x
  void shift_particles();   // Xu et al. (2009) Eq. 23-24 when scheme.shifting asks for it

  void set_initial_velocity();  // time.initial_velocity 'poiseuille' or 'rest'
  void restore(const RestartState& state);

  Parameters params_;
  MPI_Comm comm_;
  Channel channel_;
  ParticleStore& particles_;
  DomainDecomposition decomposition_;
  std::size_t global_fluid_ = 0, global_edge_ = 0, global_dummy_ = 0;
  CellList cells_;
  NeighbourList neighbours_;
  std::unique_ptr<ViscousTerm> viscous_;
  std::unique_ptr<WallPressureRule> wall_pressure_;
  std::unique_ptr<WallVelocityRule> wall_velocity_;
  std::unique_ptr<GradientCorrection> gradient_correction_;
  std::unique_ptr<GradientCorrection> laplacian_correction_;
  WallStencil wall_stencil_;  // fluid around each wall particle (extrapolated wall rules)
  std::unique_ptr<ParticleShifting> shifting_;
  PressureSolver pressure_solver_;
  PressureSystem pressure_system_;
  FlowRateControl flow_control_;
  SteadyStateDetector steady_;
  FieldSampler sampler_;
  StageTimes times_;

  // Physical constants of the run.
  double volume_, mass_, density_, nu_, h_, eta2_, channel_area_;
  // Weight of u^n in the move, r += dt ((1 - w) u^{n+1} + w u^n): 0 for Eq. 9, 1/2 for the
  // trapezoidal rule (scheme.position_update).
  double start_velocity_weight_ = 0;
  // The PPE source div u* is taken on r^n + divergence_shift_ dt u*: 0 for Eq. 11 as published,
  // 1/2 or 1 (scheme.divergence_positions, sph/displaced_divergence.hpp).
  double divergence_shift_ = 0;

  // State carried between steps (all of it goes into the restart file).
  double time_ = 0;
  std::int64_t step_ = 0;
  double body_force_ = 0;
  double max_acceleration_ = 0;
  double next_snapshot_time_ = 0;
  std::int64_t snapshot_index_ = 0;
  double next_restart_time_ = 0;
  double wall_before_ = 0;     // wall seconds of the legs before this one (restart file)
  double leg_start_wtime_ = -1;  // omp_get_wtime() at the start of run(); -1 before it

  // Work arrays of the step.
  double dt_ = 0;
  std::vector<double> u_star_, v_star_, visc_x_, visc_y_, divergence_, grad_x_, grad_y_;
  std::vector<double> start_u_, start_v_;  // u^n of the step (scheme.position_update = 'mean_velocity')
  std::vector<double> unknown_pressure_, dummy_offset_, corrected_divergence_;
  std::vector<double> viscous_u_, viscous_v_;  // velocities the viscous term sees (wall rule)
  ParticleStore before_step_;  // the state a blow-up rolls back to (kept to reuse its storage)
  StepReport report_;
  std::optional<InitialField> initial_field_;  // where an 'interpolated' start came from
};

}  // namespace isph
