// The ISPH time step of Lee et al. (2007), section 2.1: a projection method (Chorin 1968;
// Cummins & Rudman 1999) with explicit Euler in time, or with the explicit midpoint rule
// (scheme.time_integration). One step is the sequence of stages in Integrator::step(), each a
// member function that implements one equation. The integrator owns
// the particles, the neighbour search, the scheme's strategies (chosen once from the typed
// options) and the work arrays of the step; the run around it (end conditions, output) is
// time/simulation.hpp.
#pragma once
#include <mpi.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "boundary/walls.hpp"
#include "diagnostics/forces.hpp"
#include "diagnostics/surface_force.hpp"
#include "forcing/flow_rate.hpp"
#include "geometry/channel.hpp"
#include "input/parameters.hpp"
#include "io/hdf5_io.hpp"
#include "parallel/domain_decomposition.hpp"
#include "particles/cell_list.hpp"
#include "pressure/ppe_solver.hpp"
#include "refinement/zones.hpp"
#include "sph/kernels.hpp"
#include "sph/operators.hpp"
#include "sph/shifting.hpp"
#include "time/initial_field.hpp"
#include "util/stage_timer.hpp"

namespace isph {

/// The distribution quality of one group of fluid particles (a level, or the interface rows).
struct GroupQuality {
  double fluid = 0;
  double kernel_sum_min = 0, kernel_sum_max = 0, kernel_sum_rms = 0;  // rms deviation from the mean
  double divergence_rms = 0;  // |div u| h / U0
};

/// Distribution quality and divergence error (diagnostics/quality.hpp), when measured.
struct QualityReport {
  bool measured = false;
  double kernel_sum_min = 0, kernel_sum_max = 0, kernel_sum_rms = 0;  // rms deviation from the mean
  double min_spacing = 0;                     // over the finest level's spacing (dr if uniform)
  double divergence_rms = 0, divergence_max = 0;  // |div u| h / U0
  std::vector<GroupQuality> levels;  // a graded run's levels 0, 1, ... (empty if uniform)
  GroupQuality interface;            // a graded run's fluid with a neighbour of another level
  double waiting_merges = 0;         // a graded run's fluid finer than its place (no group yet)
  /// A graded run's closest pair (row a fluid): its midpoint, ids and levels.
  double closest_x = 0, closest_y = 0, closest_id_a = -1, closest_id_b = -1, closest_level_a = -1,
         closest_level_b = -1;
};

/// A graded run's groups in quality.csv order: the levels, then the interface rows.
inline std::vector<const GroupQuality*> graded_groups(const QualityReport& q) {
  std::vector<const GroupQuality*> groups;
  for (const GroupQuality& g : q.levels) groups.push_back(&g);
  if (!q.levels.empty()) groups.push_back(&q.interface);
  return groups;
}

/// What one step measured (the forces are those of the fluid on the body).
struct StepReport {
  double t = 0, dt = 0;
  WallForce body, plates;        // integrator's pair forces (pressure level as solved)
  WallForce body_coefficients;   // Cd / Cl parts: level-free pressure, 2 F / (rho U0^2 D)
  WallForce surface_coefficients;  // the same by the true-surface integral (diagnostics/surface_force.hpp)
  double body_force = 0;         // F_e [length/time^2]
  double bulk_velocity = 0;      // U_b = Q/H after the step
  double max_speed = 0;
  double drive_x = 0;            // F_e times the fluid mass (the momentum budget's input)
  SolveStats ppe;
  QualityReport quality;
  std::int64_t splits = 0, merges = 0;  // refinement and coarsening of this step (all ranks)
  bool rebalanced = false;               // the slabs were re-cut at this step
};

class Integrator {
public:
  /// Builds the channel of `params` and sets its state: the particles and step scalars of
  /// `restart` if given, else the start time.initial_velocity asks for (with 'interpolated',
  /// what it read goes to `initial_field`); then keeps this rank's share.
  Integrator(const Parameters& params, MPI_Comm comm, const RestartState* restart,
             std::optional<InitialField>* initial_field);
  ~Integrator();

  /// Advances one step; on a blow-up restores the state before the step and returns a message.
  std::optional<std::string> step();

  /// This rank's particles: the owned ones first, then ghosts (parallel/domain_decomposition.hpp).
  const ParticleStore& particles() const { return particles_; }
  ParticleStore& particles() { return particles_; }
  DomainDecomposition& decomposition() { return decomposition_; }
  const DomainDecomposition& decomposition() const { return decomposition_; }
  const NeighbourList& neighbours() const { return neighbours_; }
  const StepReport& last_step() const { return report_; }
  const StepScalars& state() const { return state_; }
  double time() const { return state_.time; }
  std::int64_t step_count() const { return state_.step; }
  const Channel& channel() const { return channel_; }
  StageTimes& stage_times() { return times_; }
  /// Global particle counts by kind.
  std::size_t global_count(Kind k) const;
  /// A graded run's fluid particles by level over all ranks (empty if uniform; collective).
  std::vector<std::int64_t> fluid_per_level() const;
  /// Slab re-cuts by cost in this leg of the run (rebalance_slabs).
  int slab_recuts() const { return slab_recuts_; }
  /// Strays the coarse fluid absorbed in this leg (refinement.strays = 'absorb').
  std::int64_t absorbed_strays() const { return absorbed_strays_; }
  /// Force on the body with the pressure level measured from its mean edge pressure (summed
  /// over the ranks).
  WallForce level_free_body_force() const;
  /// Drops what the pressure solver carries between steps (AMG hierarchy, warm starts of the
  /// compatibility solve), so the run goes on as a run started from a restart written now
  /// without a replay start will (what MPI runs do at a restart).
  void forget_solver_history() { pressure_solver_.invalidate(); }
  /// On one rank, the state at the start of the step that built the present AMG hierarchy (the
  /// last renumbering): restart files carry it, and a run restored from one replays from it
  /// to the restart's step, so that it goes on with the very hierarchy and warm starts of the
  /// uninterrupted run (at most ppe.amg_reuse_steps steps of replay).
  const std::optional<ReplayStart>& replay_start() const { return replay_start_; }
  /// Steps replayed when the run was restored (0: none, or the replay did not reproduce the
  /// restart's state and the run went on from that state with a fresh hierarchy).
  std::int64_t replayed_steps() const { return replayed_steps_; }
  /// Bytes held by the particle arrays, the neighbour list and the PPE arrays (this rank).
  std::size_t particle_bytes() const { return particles_.held_bytes() + before_step_.held_bytes(); }
  std::size_t neighbour_bytes() const { return neighbours_.held_bytes(); }
  std::size_t ppe_bytes() const { return pressure_system_.held_bytes() + pressure_solver_.held_bytes(); }

private:
  void set_initial_velocity();  // time.initial_velocity 'poiseuille' or 'rest'
  void restore(const ParticleStore& particles, const StepScalars& step_state);
  /// From the replay start (restored) to the restart's step; falls back to the restart's own
  /// state with a fresh hierarchy if the replay does not reproduce it bit for bit.
  void replay_to(const RestartState& restart);

  // Stages of the step, in order.
  void exchange_halo();     // adaptation and migration (with a new PPE numbering), sort, ghosts
  void find_neighbours();   // cell list, pairs, grad W (Eq. 2), renormalisation, wall stencil
  void choose_time_step();  // Eq. 14: CFL, force and viscous limits at the smallest h
  // The projection of the step (scheme.time_integration); false if a pressure solve failed.
  // Euler: Eqs. 5-9 once with dt. Midpoint: Eqs. 5-9 with dt/2 to (r, u)^{n+1/2}; the neighbours
  // there; Eq. 5 from u^n with the viscous term of u^{n+1/2}, the PPE on r^{n+1/2} with its source
  // on r^{n+1} = r^n + dt u^{n+1/2} (sph/displaced_divergence.hpp), Eq. 8; the move to r^{n+1}.
  // Each stage's velocity is projected. On the channel's start-up the rule's time error is a
  // fiftieth of Euler's at the same dt (TimeIntegration.MidpointRuleHasASmallerTimeError).
  bool advance_euler();
  bool advance_midpoint();
  // Eq. 5 from u_base (u^n) with the viscous term of the particles' u, F_e from the constant
  // flow rate (section 3.1)
  void predict_velocity(const std::vector<double>& u_base, const std::vector<double>& v_base);
  // predict_velocity, then the PPE for u* (divergence_of, assemble_pressure, solve_pressure);
  // false if the solve did not converge
  bool predict_and_solve_pressure(const std::vector<double>& u_base, const std::vector<double>& v_base,
                                  const std::vector<double>* move_u = nullptr,
                                  const std::vector<double>* move_v = nullptr, double displacement_time = 0);
  /// Eq. 11 of u, the walls' share of the body force (f_x, f_y) taken out when the wall
  /// pressure carries it; with displacement_time > 0 on the positions moved by that time at
  /// the velocity (move_u, move_v).
  void divergence_of(const std::vector<double>& u, const std::vector<double>& v, double body_force_x,
                     double body_force_y, const std::vector<double>* move_u = nullptr,
                     const std::vector<double>* move_v = nullptr, double displacement_time = 0);
  // Eq. 7 with that divergence and the Laplacian of Eq. 13, the dummies' offsets for the body
  // force F_e = body_force
  void assemble_pressure(double body_force_x, double body_force_y);
  void solve_pressure();    // BiCGSTAB + BoomerAMG; dummies from their edge particle (2.3)
  // After splits and merges (graded runs): u^n -= dt grad q / rho with lap q = rho S / dt
  // (Eqs. 7, 8 with F_e = 0), S the change the splits and merges made to div u^n (on the
  // particles before them: keep_divergence_before_resampling); q is no pressure of the flow and
  // is dropped. Without it the step's own projection removes the resampling divergence, and its
  // pressure carries a pulse that the body feels (studies/resampling_pulse: on the D/80 square
  // a median Cd jump of 2.6 at the adaptation steps plain, 0.027 projected).
  void project_resampled_velocity();
  // ppe.projection_sweeps further projections of u^{n+1} (explicit Euler), their q added to p;
  // false if a solve did not converge
  bool sweep_projection();
  void subtract_pressure_gradient(const std::vector<double>& q);  // u -= dt grad q / rho (Eq. 8)
  void measure_forces();    // force of the fluid on the body and plates (pairs of Eqs. 10, 12),
                            // and on the body by the true-surface integral
  void correct_velocity();  // Eq. 8 with the pressure gradient of Eq. 10
  void measure_quality();   // kernel-sum spread, spacing, div u^(n+1) (Eq. 11) when due
  void move_particles();    // Eq. 9 (or its trapezoidal form), periodic wrap in x
  void move_from_step_start();  // midpoint rule: r^{n+1} = r^n + dt u^{n+1/2}, periodic wrap
  void shift_particles();   // Xu et al. (2009) Eq. 23-24 when scheme.shifting asks for it
  // Part of exchange_halo: splits and merges (refinement/split_merge.hpp) where particles have
  // crossed into a zone of another level, at the steps that renumber the PPE rows anyway.
  void keep_divergence_before_resampling();  // div u^n on the particles before adaptation
  void adapt_resolution();
  // Part of exchange_halo: with MPI ranks, re-cuts the slabs into equal shares of the last
  // neighbour list's pairs when the largest rank's share passes run.rebalance_threshold times
  // the mean (parallel/domain_decomposition.hpp), at the steps that renumber anyway.
  void rebalance_slabs();

  // The velocities the viscous term sees this step: the particles' own, or with the wall
  // particles' values from scheme.wall_velocity (set in predict_velocity).
  // With projection sweeps the forces are measured after u^{n+1} is set, so the viscous term's
  // velocities are kept apart from the particles' even when no wall rule changes them.
  bool keeps_viscous_velocities() const { return wall_velocity_->computes() || params_.ppe.projection_sweeps > 0; }
  const std::vector<double>& viscous_u() const { return keeps_viscous_velocities() ? viscous_u_ : particles_.u; }
  const std::vector<double>& viscous_v() const { return keeps_viscous_velocities() ? viscous_v_ : particles_.v; }

  Parameters params_;
  MPI_Comm comm_;
  Kernel kernel_;
  RefinementZones zones_;
  int slab_recuts_ = 0;
  std::int64_t absorbed_strays_ = 0;
  double resampling_shift_time_ = 0;  // the displacement time of div u^n before and after resampling
  Channel channel_;
  ParticleStore& particles_;
  std::optional<SurfaceForce> surface_force_;  // with a body
  double h_min_, h_max_;  // smallest and largest smoothing length over all ranks [length]
  DomainDecomposition decomposition_;
  std::size_t global_counts_[3] = {0, 0, 0};  // by Kind
  CellList cells_;
  NeighbourList neighbours_;
  std::unique_ptr<ViscousTerm> viscous_;
  std::unique_ptr<WallPressureRule> wall_pressure_;
  std::unique_ptr<WallVelocityRule> wall_velocity_;
  std::unique_ptr<GradientCorrection> gradient_correction_;
  std::unique_ptr<GradientCorrection> laplacian_correction_;  // 'none' where the gradient's serve
  const Renormalisation* laplacian_matrices_;                 // the PPE Laplacian's, or nullptr
  WallStencil wall_stencil_;  // fluid around each wall particle (extrapolated wall rules)
  std::unique_ptr<ParticleShifting> shifting_;
  const Renormalisation* shifting_matrices_;  // the shift's Taylor term's correction, or nullptr
  PressureSolver pressure_solver_;
  PressureSystem pressure_system_;
  FlowRateControl flow_control_;
  StageTimes times_;

  // Physical constants of the run.
  double density_, gravity_y_, nu_, channel_area_;  // gravity_y_: physics.gravity_y
  double fluid_mass_ = 0;  // sum of the fluid masses over all ranks
  // Weight of u^n in the move, r += dt ((1 - w) u^{n+1} + w u^n): 0 for Eq. 9, 1/2 for the
  // trapezoidal rule (scheme.position_update).
  double start_velocity_weight_ = 0;
  // The PPE source div u* is taken on r^n + divergence_shift_ dt u*: 0 for Eq. 11 as published,
  // 1/2 or 1 (scheme.divergence_positions, sph/displaced_divergence.hpp).
  double divergence_shift_ = 0;

  // State carried between steps (all of it goes into the restart file).
  StepScalars state_;

  // Work arrays of the step.
  double dt_ = 0;
  std::vector<double> u_star_, v_star_, visc_x_, visc_y_, divergence_, grad_x_, grad_y_;
  std::vector<double> source_u_, source_v_;  // the PPE source's velocity (divergence_of)
  // u^n of the step (scheme.position_update = 'mean_velocity'; the midpoint rule)
  std::vector<double> start_u_, start_v_;
  // The midpoint rule's r^n (owned) and u^{n+1/2} (owned and ghosts)
  std::vector<double> start_x_, start_y_, half_u_, half_v_;
  std::vector<double> unknown_pressure_, dummy_offset_, corrected_divergence_;
  std::vector<double> viscous_u_, viscous_v_;  // velocities the viscous term sees (wall rule)
  ParticleStore before_step_;  // the state a blow-up rolls back to (kept to reuse its storage)
  std::optional<ReplayStart> replay_start_;
  std::int64_t replayed_steps_ = 0;
  StepReport report_;
};

}  // namespace isph
