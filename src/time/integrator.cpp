#include "time/integrator.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "diagnostics/health.hpp"
#include "diagnostics/quality.hpp"
#include "refinement/split_merge.hpp"
#include "sph/displaced_divergence.hpp"
#include "util/parallel.hpp"

namespace isph {

namespace {
double smallest(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}
double largest(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}
double position_update_weight(PositionUpdate rule) {
  return rule == PositionUpdate::mean_velocity ? 0.5 : 0.0;
}
double divergence_shift(DivergencePositions positions) {
  switch (positions) {
    case DivergencePositions::end: return 1.0;
    case DivergencePositions::midpoint: return 0.5;
    case DivergencePositions::start: break;
  }
  return 0.0;
}
}  // namespace

// The channel is built whole on every rank, so h_min_ and h_max_ are global; the ghost halo is
// one largest support wide, the cells one smallest support (larger particles look further out).
// The midpoint rule finds neighbours again after its half step, in which two particles close in
// by at most C_cfl h_min (Eq. 14 at the step's speed): its halo is wider by twice that, for
// speeds that grow during the step.
Integrator::Integrator(const Parameters& params, MPI_Comm comm, const RestartState* restart,
                       std::optional<InitialField>* initial_field)
    : params_(params),
      comm_(comm),
      kernel_(params.scheme.kernel),
      zones_(params),
      channel_(build_channel(params)),
      particles_(channel_.particles),
      h_min_(smallest(channel_.particles.h)),
      h_max_(largest(channel_.particles.h)),
      decomposition_(comm, channel_.box,
                     kernel_.support_over_h() * h_max_ +
                         (params.scheme.time_integration == TimeIntegration::midpoint ? 2 * params.time.cfl * h_min_ : 0.0),
                     channel_.particles),
      cells_(channel_.box, kernel_.support_over_h() * h_min_),
      viscous_(make_viscous_term(params.scheme.viscous, params.kinematic_viscosity(),
                                 params.scheme.eta2_factor,
                                 params.refinement.levels > 0 ||
                                     params.scheme.viscous_correction == ViscousCorrection::always)),
      wall_pressure_(make_wall_pressure_rule(params.scheme.wall_pressure)),
      wall_velocity_(make_wall_velocity_rule(params.scheme.wall_velocity)),
      gradient_correction_(make_gradient_correction(params.scheme.gradient_correction)),
      // The Laplacian's renormalisation is the gradient's own matrices when those are it.
      laplacian_correction_(make_gradient_correction(
          params.scheme.laplacian_correction == LaplacianCorrection::renormalised &&
                  params.scheme.gradient_correction != Correction::renormalised
              ? Correction::renormalised
              : Correction::none)),
      laplacian_matrices_(params.scheme.laplacian_correction == LaplacianCorrection::none ? nullptr
                          : laplacian_correction_->matrices() ? laplacian_correction_->matrices()
                                                              : gradient_correction_->matrices()),
      shifting_(make_shifting({params.scheme.shifting, params.scheme.shifting_coefficient,
                               params.scheme.fickian_coefficient, params.scheme.kernel,
                               params.scheme.h_over_dr})),
      shifting_matrices_(params.scheme.shifting_gradient == ShiftingGradient::corrected
                             ? gradient_correction_->matrices()
                             : nullptr),
      pressure_solver_(comm, params.ppe),
      flow_control_(params.physics.bulk_velocity,
                    fluid_volume(channel_.particles, channel_.particles.size()) /
                        (params.geometry.channel_height * params.domain_length())),
      density_(params.physics.density),
      gravity_y_(params.physics.gravity_y),
      nu_(params.kinematic_viscosity()),
      channel_area_(params.geometry.channel_height * params.domain_length()),
      start_velocity_weight_(position_update_weight(params.scheme.position_update)),
      divergence_shift_(divergence_shift(params.scheme.divergence_positions)) {
  if (channel_.body) surface_force_.emplace(params.geometry.body, params.geometry.diameter);
  flow_control_.set_ramp_time(params.time.ramp_time);
  for (std::size_t a = 0; a < particles_.size(); ++a)
    if (particles_.kind[a] == Kind::fluid) fluid_mass_ += particles_.mass[a];
  // One rank replays from the restart's replay start (see replay_start()).
  const bool replay = restart && restart->replay && decomposition_.ranks() == 1;
  if (restart) {
    restore(replay ? restart->replay->particles : restart->particles,
            replay ? restart->replay->step_state : restart->step_state);
  } else if (params.time.initial_velocity == InitialVelocity::interpolated) {
    *initial_field = interpolate_initial_field(params.time.initial_velocity_file, params, channel_);
    state_.body_force = (*initial_field)->body_force;
  } else {
    set_initial_velocity();
  }
  for (Kind k : {Kind::fluid, Kind::edge, Kind::dummy})
    global_counts_[static_cast<int>(k)] = particles_.count(k);
  decomposition_.keep_owned(particles_);
  if (replay) replay_to(*restart);
}

Integrator::~Integrator() = default;

void Integrator::replay_to(const RestartState& restart) {
  const std::int64_t from = state_.step;
  std::optional<std::string> mismatch;
  while (!mismatch && state_.step < restart.step_state.step)
    if (auto problem = step()) mismatch = "a replayed step failed: " + *problem;
  if (!mismatch) {
    bool same = state_.step == restart.step_state.step && state_.time == restart.step_state.time &&
                state_.body_force == restart.step_state.body_force &&
                state_.max_acceleration == restart.step_state.max_acceleration &&
                particles_.size() == restart.particles.size();
    if (same)
      ParticleStore::for_each_field_pair(particles_, restart.particles,
                                         [&](const FieldInfo& info, const auto& a, const auto& b) {
                                           if (info.in_restart) same = same && a == b;
                                         });
    if (!same) mismatch = "the replayed state differs from the restart's (another build or hypre?)";
  }
  times_ = {};  // the replay is set-up, not steps of this leg
  if (!mismatch) {
    replayed_steps_ = state_.step - from;
    return;
  }
  if (decomposition_.rank() == 0)
    std::cerr << "isph: warning: " << params_.restart.file << ": " << *mismatch
              << "; continuing from the restart's state with a fresh AMG hierarchy\n";
  restore(restart.particles, restart.step_state);
  decomposition_.adopt(particles_);
  pressure_solver_.invalidate();
  replay_start_.reset();
  replayed_steps_ = 0;
}

std::size_t Integrator::global_count(Kind k) const { return global_counts_[static_cast<int>(k)]; }

std::vector<std::int64_t> Integrator::fluid_per_level() const {
  if (zones_.uniform()) return {};
  std::vector<std::int64_t> count(zones_.levels() + 1, 0);
  for (std::size_t a = 0; a < decomposition_.owned(); ++a)
    if (particles_.kind[a] == Kind::fluid) ++count.at(particles_.level[a]);
  for (std::int64_t& c : count) c = decomposition_.sum(c);
  return count;
}

void Integrator::set_initial_velocity() {
  const double half_h = 0.5 * channel_.height;
  for (std::size_t a = 0; a < particles_.size(); ++a) {
    particles_.u[a] = particles_.v[a] = particles_.p[a] = 0;
    if (particles_.kind[a] != Kind::fluid || params_.time.initial_velocity == InitialVelocity::rest) continue;
    const double eta = particles_.y[a] / half_h;  // plane Poiseuille profile of bulk U0
    particles_.u[a] = 1.5 * params_.physics.bulk_velocity * (1 - eta * eta);
  }
}

void Integrator::restore(const ParticleStore& restored, const StepScalars& step_state) {
  const ParticleStore& built = channel_.particles;
  // Splits and merges change the fluid count of a graded run; the walls never change.
  const bool fluid_count_fixed = zones_.uniform();
  if ((fluid_count_fixed && restored.size() != built.size()) ||
      (fluid_count_fixed && restored.count(Kind::fluid) != built.count(Kind::fluid)) ||
      restored.count(Kind::edge) != built.count(Kind::edge) || restored.count(Kind::dummy) != built.count(Kind::dummy))
    throw std::runtime_error(params_.restart.file +
                             ": restart state does not match the geometry of the parameters");
  // Wall particles never move: their interpolation partners are the built geometry's (by id;
  // particles_ is the built store itself, so keep them before it is overwritten).
  std::vector<std::int64_t> partner_of_id(built.size());
  std::vector<double> owner_weight_of_id(built.size());
  for (std::size_t a = 0; a < built.size(); ++a) {
    partner_of_id.at(built.id[a]) = built.partner_id[a];
    owner_weight_of_id.at(built.id[a]) = built.owner_weight[a];
  }
  particles_ = restored;
  for (std::size_t a = 0; a < particles_.size(); ++a) {
    if (particles_.kind[a] == Kind::fluid) continue;  // fluid ids may be new (splits)
    particles_.partner_id[a] = partner_of_id.at(particles_.id[a]);
    particles_.owner_weight[a] = owner_weight_of_id.at(particles_.id[a]);
  }
  particles_.refresh_owner_indices();
  state_ = step_state;
}

// ---------------------------------------------------------------------------------------------
// The step.

std::optional<std::string> Integrator::step() {
  decomposition_.drop_ghosts(particles_);
  before_step_ = particles_;
  const ParticleStore& before = before_step_;
  const double body_force_before = state_.body_force, max_acceleration_before = state_.max_acceleration;
  auto undo = [&](const std::string& message) {
    particles_ = before;
    decomposition_.adopt(particles_);
    pressure_solver_.invalidate();  // its numbering may belong to a migration undone here
    state_.body_force = body_force_before;
    state_.max_acceleration = max_acceleration_before;
    std::ostringstream msg;
    msg << "blow-up in step " << state_.step + 1 << " (t = " << state_.time << " -> " << state_.time + dt_
        << "): " << message;
    return std::optional<std::string>(msg.str());
  };

  exchange_halo();
  find_neighbours();
  choose_time_step();
  if (report_.splits + report_.merges > 0 && params_.refinement.resampling == Resampling::projected)
    project_resampled_velocity();
  const bool solved = params_.scheme.time_integration == TimeIntegration::midpoint ? advance_midpoint()
                                                                                   : advance_euler();
  if (!solved) {
    std::ostringstream msg;
    msg << "pressure solve did not converge (" << report_.ppe.iterations
        << " iterations, relative residual " << report_.ppe.relative_residual << ")";
    return undo(msg.str());
  }
  shift_particles();
  state_.time += dt_;
  ++state_.step;

  report_.t = state_.time;
  report_.dt = dt_;
  report_.body_force = state_.body_force;
  report_.bulk_velocity = decomposition_.sum(
      bulk_velocity(particles_, particles_.u, channel_area_, decomposition_.owned()));
  const HealthLimits limits{params_.stability.max_speed_factor * params_.physics.bulk_velocity,
                            0.5 * channel_.height,
                            params_.stability.penetration_depth * params_.geometry.dr,
                            channel_.body.get()};
  if (auto problem = decomposition_.first_message(check_health(particles_, limits, decomposition_.owned()))) {
    state_.time -= dt_;
    --state_.step;
    return undo(*problem);
  }
  return std::nullopt;
}

bool Integrator::predict_and_solve_pressure(const std::vector<double>& u_base, const std::vector<double>& v_base,
                                            const std::vector<double>* move_u, const std::vector<double>* move_v,
                                            double displacement_time) {
  predict_velocity(u_base, v_base);
  divergence_of(u_star_, v_star_, state_.body_force, gravity_y_, move_u, move_v, displacement_time);
  assemble_pressure(state_.body_force, gravity_y_);
  solve_pressure();
  return report_.ppe.converged;
}

bool Integrator::advance_euler() {
  if (!predict_and_solve_pressure(particles_.u, particles_.v)) return false;
  if (params_.ppe.projection_sweeps == 0) {
    measure_forces();
    correct_velocity();
  } else {
    correct_velocity();
    if (!sweep_projection()) return false;
    measure_forces();  // with the pressure of all the projections
  }
  measure_quality();
  move_particles();
  return true;
}

bool Integrator::advance_midpoint() {
  const std::size_t owned = decomposition_.owned();
  const double dt = dt_;
  start_x_.assign(particles_.x.begin(), particles_.x.begin() + owned);
  start_y_.assign(particles_.y.begin(), particles_.y.begin() + owned);
  start_u_.assign(particles_.u.begin(), particles_.u.begin() + owned);
  start_v_.assign(particles_.v.begin(), particles_.v.begin() + owned);
  // The half step: Eqs. 5-9 with dt/2 (the source where scheme.divergence_positions puts it).
  dt_ = 0.5 * dt;
  if (!predict_and_solve_pressure(start_u_, start_v_)) return false;
  correct_velocity();
  move_particles();
  // The midpoint state on the ghosts too; the halo is wide enough for the half step's motion
  // (constructor), so the neighbours there are those one rank finds.
  decomposition_.update_ghosts({&particles_.x, &particles_.y, &particles_.u, &particles_.v});
  find_neighbours();
  // The step from t^n with the midpoint's viscous term, Laplacian and gradient; its source on
  // the end positions r^{n+1} = r^{n+1/2} + (dt/2) u^{n+1/2}, known before the solve.
  dt_ = dt;
  half_u_ = particles_.u;
  half_v_ = particles_.v;
  if (!predict_and_solve_pressure(start_u_, start_v_, &half_u_, &half_v_, 0.5 * dt)) return false;
  measure_forces();
  correct_velocity();
  measure_quality();
  move_from_step_start();
  return true;
}

void Integrator::exchange_halo() {
  ScopedStage timer(times_, Stage::neighbours);
  report_.splits = report_.merges = 0;
  // A new AMG hierarchy is the one moment the hypre row partition may change: particles that
  // drifted into another slab move rank then, and the rows are renumbered in cell order.
  const bool local_due = pressure_solver_.rebuild_due(pressure_system_.rows());
  const bool renumber = decomposition_.any(local_due);
  if (renumber && !local_due) pressure_solver_.invalidate();
  if (renumber && decomposition_.ranks() == 1) {
    // The step about to build a hierarchy starts from before_step_ (ghosts dropped, state_ as
    // at the step's start): the replay start of every restart written until the next one.
    if (!replay_start_) replay_start_.emplace();
    replay_start_->particles = before_step_;
    replay_start_->step_state = state_;
  }
  if (renumber) rebalance_slabs();
  if (renumber && !zones_.uniform() && params_.refinement.resampling == Resampling::projected)
    keep_divergence_before_resampling();
  if (renumber) adapt_resolution();
  if (renumber) decomposition_.migrate(particles_);
  if (state_.step % params_.time.sort_interval == 0) {
    cells_.bin(particles_.x, particles_.y);
    particles_.reorder(cells_.sorted_order());
  }
  number_unknowns(particles_, decomposition_.owned(), renumber, comm_, pressure_system_,
                  wall_pressure_->extrapolates());
  decomposition_.exchange_ghosts(particles_, pressure_system_.column_of);
}

void Integrator::rebalance_slabs() {
  report_.rebalanced = false;
  const std::size_t owned = decomposition_.owned();
  // The last neighbour list's rows are this store's particles unless a rollback or a restart
  // replaced them; then there is no measured cost, and this waits for the next rebuild step.
  const bool measured = neighbours_.rows() == owned && particles_.size() == owned;
  if (!decomposition_.distributed() || decomposition_.any(!measured)) return;
  std::vector<double> pairs(owned);
  for (std::size_t a = 0; a < owned; ++a) pairs[a] = static_cast<double>(neighbours_.offset[a + 1] - neighbours_.offset[a]);
  const double local = static_cast<double>(neighbours_.offset[owned]);
  if (decomposition_.imbalance(local) <= params_.run.rebalance_threshold) return;
  report_.rebalanced = decomposition_.rebalance(particles_, pairs);
  if (report_.rebalanced) ++slab_recuts_;
}

// The divergence of u^n on the particles as they stand, before splits and merges change them,
// on the positions the step's source uses (the step before's dt: this step's is not chosen
// yet; project_resampled_velocity takes the same shift).
void Integrator::keep_divergence_before_resampling() {
  const std::size_t owned = decomposition_.owned();
  std::vector<std::int32_t> no_columns(owned, -1);
  decomposition_.exchange_ghosts(particles_, no_columns);
  find_neighbours();
  resampling_shift_time_ = divergence_shift_ * dt_;
  divergence_of(particles_.u, particles_.v, 0.0, 0.0, &particles_.u, &particles_.v, resampling_shift_time_);
  std::copy(divergence_.begin(), divergence_.begin() + owned, particles_.divergence_before_resampling.begin());
  decomposition_.drop_ghosts(particles_);
}

void Integrator::adapt_resolution() {
  report_.splits = report_.merges = 0;
  if (zones_.uniform()) return;
  // One level per pass, so a particle that crossed two zone faces since the last adaptation
  // (the transition bands make that rare) splits twice.
  for (int pass = 0; pass < zones_.levels(); ++pass) {
    const std::int64_t local = count_splits(particles_, particles_.size(), zones_);
    if (decomposition_.sum(local) == 0) break;
    std::int64_t largest_id = 0;
    for (std::int64_t id : particles_.id) largest_id = std::max(largest_id, id);
    const std::int64_t first_new_id = static_cast<std::int64_t>(decomposition_.max(static_cast<double>(largest_id))) +
                                      1 + 3 * decomposition_.exclusive_sum(local);
    // The daughters' velocities from the parents' velocity gradients, fitted with the other
    // ranks' particles near the slab faces present (ghosts), as one rank would fit them.
    const std::size_t owned = particles_.size();
    std::vector<std::array<double, 4>> gradients(owned, std::array<double, 4>{0, 0, 0, 0});
    if (params_.refinement.resampling == Resampling::projected) {
      std::vector<std::int32_t> no_columns(owned, -1);
      decomposition_.adopt(particles_);  // the daughters of an earlier pass are owned
      decomposition_.exchange_ghosts(particles_, no_columns);
      cells_.bin(particles_.x, particles_.y);
      gradients = split_velocity_gradients(particles_, owned, zones_, cells_, channel_.box, kernel_.support_over_h());
      decomposition_.drop_ghosts(particles_);
    }
    split_particles(particles_, zones_, density_, first_new_id, &gradients);
    report_.splits += decomposition_.sum(local);
  }
  // The other ranks' particles near the slab faces, which merged particles keep clear of.
  NearbyParticles other_ranks;
  if (decomposition_.distributed()) {
    const std::size_t owned = particles_.size();
    std::vector<std::int32_t> no_columns(owned, -1);
    decomposition_.adopt(particles_);  // the daughters are owned
    decomposition_.exchange_ghosts(particles_, no_columns);
    other_ranks.x.assign(particles_.x.begin() + owned, particles_.x.end());
    other_ranks.y.assign(particles_.y.begin() + owned, particles_.y.end());
    other_ranks.level.assign(particles_.level.begin() + owned, particles_.level.end());
    decomposition_.drop_ghosts(particles_);
  }
  std::int64_t absorbed = 0;
  report_.merges = decomposition_.sum(merge_particles(particles_, zones_, density_, channel_.box, params_.refinement.strays, &absorbed, &other_ranks));
  absorbed_strays_ += decomposition_.sum(absorbed);
  particles_.refresh_owner_indices();
  decomposition_.adopt(particles_);
  global_counts_[static_cast<int>(Kind::fluid)] =
      static_cast<std::size_t>(decomposition_.sum(static_cast<std::int64_t>(particles_.count(Kind::fluid))));
}

void Integrator::find_neighbours() {
  ScopedStage timer(times_, Stage::neighbours);
  cells_.bin(particles_.x, particles_.y);
  build_neighbour_list(cells_, channel_.box, particles_.x, particles_.y, particles_.h, kernel_.support_over_h(),
                       neighbours_, decomposition_.owned());
  const bool stencil = wall_pressure_->extrapolates() || wall_velocity_->computes();
  kernel_.visit(h_max_, [&](auto kernel) {
    using K = typename decltype(kernel)::kernel_type;
    fill_kernel_gradients(kernel, particles_.h, neighbours_, gradient_correction_->needs_kernel_values());
    if (stencil)
      build_wall_stencil(neighbours_, particles_, [](double r, double h) { return ScaledKernel<K>{h}.W(r); },
                         [&](Wall w, double x, double y) { return channel_.distance_to_wall(w, x, y); },
                         wall_stencil_);
  });
  gradient_correction_->update(neighbours_, particles_.volume);
  laplacian_correction_->update(neighbours_, particles_.volume);
}

void Integrator::choose_time_step() {
  const std::size_t owned = decomposition_.owned();
  double max_speed = 0;
#pragma omp parallel for schedule(static) reduction(max : max_speed)
  for (std::size_t a = 0; a < owned; ++a)
    if (particles_.kind[a] == Kind::fluid)
      max_speed = std::max(max_speed, std::hypot(particles_.u[a], particles_.v[a]));
  max_speed = decomposition_.max(max_speed);
  report_.max_speed = max_speed;
  // The bulk velocity bounds the velocity scale from below: a run from rest has max|u| = 0.
  const double speed = std::max(max_speed, params_.physics.bulk_velocity);
  // The smallest h sets every limit (one global step for all resolutions).
  const double h = h_min_;
  double dt = std::min(params_.time.cfl * h / speed, params_.time.visc_coeff * h * h / nu_);
  if (state_.max_acceleration > 0) dt = std::min(dt, params_.time.force_coeff * std::sqrt(h / state_.max_acceleration));
  dt = std::min(dt, params_.time.dt_max);
  // The steps end on t_end. Over the last steps_to_end_smoothing stable steps the step is the
  // remaining time over a whole number of steps, so dt changes once by at most 1 / that number
  // and then holds (Eq. 14's limits still met): the pressure of Eq. 7 carries the divergence a
  // step removes over dt, so a step much shorter than the one before (a sliver left at t_end)
  // would spike that step's pressure drag (TimeIntegration.LastStepsEndTheRunWithoutAJumpInDt).
  constexpr double steps_to_end_smoothing = 100;
  const double remaining = params_.time.t_end - state_.time;
  if (remaining > 0 && remaining < steps_to_end_smoothing * dt)
    dt = remaining / std::ceil(remaining / dt * (1 - 1e-9));
  dt_ = dt;
}

void Integrator::predict_velocity(const std::vector<double>& u_base, const std::vector<double>& v_base) {
  ScopedStage timer(times_, Stage::operators);
  const std::size_t owned = decomposition_.owned();
  if (keeps_viscous_velocities()) {
    viscous_u_ = particles_.u;
    viscous_v_ = particles_.v;
  }
  if (wall_velocity_->computes()) {
    wall_velocity_->wall_velocities(wall_stencil_, particles_.u, particles_.v, viscous_u_, viscous_v_);
    decomposition_.update_ghosts({&viscous_u_, &viscous_v_});
  }
  viscous_->accelerations(neighbours_, particles_, viscous_u(), viscous_v(), visc_x_, visc_y_);
  u_star_.resize(particles_.size());
  v_star_.resize(particles_.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a) {
    const bool fluid = particles_.kind[a] == Kind::fluid;
    u_star_[a] = fluid ? u_base[a] + dt_ * visc_x_[a] : 0.0;
    v_star_[a] = fluid ? v_base[a] + dt_ * visc_y_[a] : 0.0;
  }
  state_.body_force = flow_control_.body_force(
      decomposition_.sum(bulk_velocity(particles_, u_star_, channel_area_, owned)), state_.time, dt_);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a)
    if (particles_.kind[a] == Kind::fluid) {
      u_star_[a] += dt_ * state_.body_force;
      v_star_[a] += dt_ * gravity_y_;
    }
  decomposition_.update_ghosts({&u_star_, &v_star_});
}

void Integrator::divergence_of(const std::vector<double>& u, const std::vector<double>& v, double body_force_x,
                               double body_force_y, const std::vector<double>* move_u,
                               const std::vector<double>* move_v, double displacement_time) {
  ScopedStage timer(times_, Stage::ppe_assembly);
  // A wall rule that carries the body force's balance in the wall pressure (dp/dn = rho f . n)
  // must not have the source take it too, from the body force's share of u* (dt f) flowing
  // into the walls: the source is that of u with each wall particle moving at dt (f . n) n
  // (the source holds differences of u only; the tangential part of f drives the flow along
  // the wall, which the pressure must not oppose), the particles moved by u itself (the fluid
  // at rest under gravity otherwise rises at dt g: Hydrostatic.*).
  const std::vector<double>*source_u = &u, *source_v = &v;
  if (wall_pressure_->carries_body_force() && (body_force_x != 0 || body_force_y != 0)) {
    source_u_.resize(u.size());
    source_v_.resize(v.size());
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < u.size(); ++a) {
      const bool fluid = particles_.kind[a] == Kind::fluid;
      const double nx = particles_.normal_x[a], ny = particles_.normal_y[a];
      const double normal_share = dt_ * (body_force_x * nx + body_force_y * ny);
      source_u_[a] = fluid ? u[a] : normal_share * nx;
      source_v_[a] = fluid ? v[a] : normal_share * ny;
    }
    source_u = &source_u_;
    source_v = &source_v_;
  }
  // Without a displacement given: the positions scheme.divergence_positions names, moved by u.
  if (!move_u) {
    move_u = &u;
    move_v = &v;
    displacement_time = divergence_shift_ * dt_;
  }
  if (displacement_time > 0)
    kernel_.visit(h_max_, [&](auto kernel) {
      displaced_velocity_divergence(kernel, neighbours_, *move_u, *move_v, *source_u, *source_v, displacement_time,
                                    particles_.volume, particles_.h,
                                    params_.scheme.gradient_correction, divergence_);
    });
  else
    velocity_divergence(neighbours_, *source_u, *source_v, particles_.volume, divergence_,
                        gradient_correction_->matrices());
}

void Integrator::assemble_pressure(double body_force_x, double body_force_y) {
  ScopedStage timer(times_, Stage::ppe_assembly);
  wall_pressure_->offsets(particles_, body_force_x, body_force_y, density_, dummy_offset_);
  PressureOptions options;
  options.laplacian_correction = laplacian_matrices_;
  if (wall_pressure_->extrapolates()) {
    options.wall_stencil = &wall_stencil_;
    options.body_force_x = body_force_x;
    options.body_force_y = body_force_y;
    // About the diagonal of a Laplacian row: 2 V / rho sum_b |F_ab| ~ 4 pi W(0) / rho.
    options.wall_row_scale = kernel_.visit(h_min_, [&](auto kernel) {
      return 4 * M_PI * kernel.W(0) / density_;
    });
  }
  // Rows numbered in exchange_halo (storage order when a new AMG hierarchy is due, kept
  // while the hierarchy is reused).
  assemble_pressure_system(neighbours_, particles_, divergence_, dummy_offset_, dt_,
                           density_, params_.scheme.eta2_factor, channel_.pressure_reference_id, pressure_system_, options);
}

void Integrator::solve_pressure() {
  const auto& rows = pressure_system_.row_particle;
  unknown_pressure_.resize(rows.size());
  // Warm start from the last pressure, moved to the level the pinned row asks for.
  const std::int32_t reference = pressure_system_.reference_row;
  const double guess_level = decomposition_.sum(reference >= 0 ? particles_.p[rows[reference]] : 0.0);
  for (std::size_t r = 0; r < rows.size(); ++r) unknown_pressure_[r] = particles_.p[rows[r]] - guess_level;
  report_.ppe = pressure_solver_.solve(pressure_system_, unknown_pressure_);
  // The symmetric gradient (Eq. 10) depends on the free level: with p_a + p_b < 0 it pulls
  // particles together (the tensile instability) and draws fluid into the walls. Lifting the
  // lowest pressure to zero keeps every pair repulsive; the forces on the body do not depend on
  // the level (level_free_body_force).
  if (params_.scheme.pressure_level == PressureLevel::minimum_zero) {
    double lowest = std::numeric_limits<double>::infinity();
    for (double p : unknown_pressure_) lowest = std::min(lowest, p);
    lowest = decomposition_.min(lowest);
    for (double& p : unknown_pressure_) p -= lowest;
  }
  times_.add(Stage::ppe_assembly, report_.ppe.transfer_seconds);
  times_.add(Stage::amg_setup, report_.ppe.setup_seconds);
  times_.add(Stage::ppe_solve, report_.ppe.solve_seconds);
  for (std::size_t r = 0; r < rows.size(); ++r) particles_.p[rows[r]] = unknown_pressure_[r];
  wall_pressure_->apply(particles_, dummy_offset_);
  decomposition_.update_ghosts({&particles_.p});
}

namespace {
WallForce summed_over_ranks(const DomainDecomposition& d, WallForce f) {
  double parts[4] = {f.pressure_x, f.pressure_y, f.viscous_x, f.viscous_y};
  d.sum(parts, 4);
  return {parts[0], parts[1], parts[2], parts[3]};
}
}  // namespace

WallForce Integrator::level_free_body_force() const {
  if (!channel_.body) return {};
  const PressureTotal edges = edge_pressure_total(particles_, Wall::body, decomposition_.owned());
  double total[2] = {edges.sum, edges.count};
  decomposition_.sum(total, 2);
  const double level = total[1] > 0 ? total[0] / total[1] : 0.0;
  return summed_over_ranks(decomposition_, wall_force(neighbours_, particles_, Wall::body, *viscous_,
                                                      density_, level,
                                                      viscous_u(), viscous_v()));
}

void Integrator::measure_forces() {
  ScopedStage timer(times_, Stage::operators);
  report_.body = report_.plates = report_.body_coefficients = report_.surface_coefficients = {};
  report_.drive_x = state_.body_force * fluid_mass_;
  if (channel_.body) {
    const WallForce f = level_free_body_force();
    const double c = 2.0 / (density_ * params_.physics.bulk_velocity * params_.physics.bulk_velocity *
                            params_.geometry.diameter);
    report_.body_coefficients = {c * f.pressure_x, c * f.pressure_y, c * f.viscous_x, c * f.viscous_y};
    // The fluid near the body is at the finest level, so its smoothing length is the smallest.
    const auto [x_first, x_last] = decomposition_.slab(decomposition_.rank());
    const WallForce s = summed_over_ranks(
        decomposition_, surface_force_->measure(particles_, decomposition_.owned(), viscous_u(), viscous_v(),
                                                density_ * nu_, kernel_, h_min_, x_first, x_last, comm_));
    report_.surface_coefficients = {c * s.pressure_x, c * s.pressure_y, c * s.viscous_x, c * s.viscous_y};
  }
  if (params_.output.momentum_budget) {
    if (channel_.body)
      report_.body = summed_over_ranks(
          decomposition_, wall_force(neighbours_, particles_, Wall::body, *viscous_, density_, 0,
                                     viscous_u(), viscous_v()));
    const WallForce bottom = summed_over_ranks(
        decomposition_, wall_force(neighbours_, particles_, Wall::bottom_plate, *viscous_, density_, 0,
                                   viscous_u(), viscous_v()));
    const WallForce top = summed_over_ranks(
        decomposition_, wall_force(neighbours_, particles_, Wall::top_plate, *viscous_, density_, 0,
                                   viscous_u(), viscous_v()));
    report_.plates = {bottom.pressure_x + top.pressure_x, bottom.pressure_y + top.pressure_y,
                      bottom.viscous_x + top.viscous_x, bottom.viscous_y + top.viscous_y};
  }
}

// The SPH projection is approximate: the divergence of the SPH pressure gradient is not the PPE
// Laplacian (Eq. 13), so u^{n+1} keeps a divergence, and the velocity a step returns to depends
// on dt (its fixed point holds (I - P) u = dt P a for the approximate projection P). Each sweep
// projects u^{n+1} again, lap q = rho div u^{n+1} / dt with the walls at rest and no body force,
// u^{n+1} -= dt grad q / rho, p += q; the sweeps converge towards the exact projection where
// the PPE Laplacian bounds div grad (doc/accuracy_studies.md has what they change).
bool Integrator::sweep_projection() {
  const SolveStats step_stats = report_.ppe;
  for (int sweep = 0; sweep < params_.ppe.projection_sweeps; ++sweep) {
    const std::vector<double> pressure = particles_.p;  // owned and ghosts
    divergence_of(particles_.u, particles_.v, 0.0, 0.0);
    assemble_pressure(0.0, 0.0);
    std::fill(particles_.p.begin(), particles_.p.end(), 0.0);  // no warm start: q is an increment
    solve_pressure();
    if (!report_.ppe.converged) return false;
    subtract_pressure_gradient(particles_.p);
    for (std::size_t a = 0; a < particles_.p.size(); ++a) particles_.p[a] += pressure[a];
  }
  report_.ppe = step_stats;
  return true;
}

void Integrator::subtract_pressure_gradient(const std::vector<double>& q) {
  ScopedStage timer(times_, Stage::operators);
  pressure_gradient(neighbours_, q, particles_.volume, density_, grad_x_, grad_y_, params_.scheme.pressure_gradient,
                    gradient_correction_->matrices());
  const std::size_t owned = decomposition_.owned();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a) {
    if (particles_.kind[a] != Kind::fluid) continue;
    particles_.u[a] -= dt_ * grad_x_[a];
    particles_.v[a] -= dt_ * grad_y_[a];
  }
  decomposition_.update_ghosts({&particles_.u, &particles_.v});
}

void Integrator::project_resampled_velocity() {
  const std::vector<double> flow_pressure = particles_.p;  // owned and ghosts
  const SolveStats step_stats = report_.ppe;
  // The source: what the splits and merges changed of div u^n (zero away from the new
  // particles, to round-off). The divergence the last step's motion left is the step's own
  // projection's to remove, as on every step: taken here, the step's pressure would lose that
  // part; near the zone faces it has a net sign (the faces' flux), and the projection would
  // carry that volume from the split faces to the merge faces, the step's pressure back again
  // as a channel-wide ramp the body's drag feels at every adaptation step.
  const std::size_t owned = decomposition_.owned();
  divergence_of(particles_.u, particles_.v, 0.0, 0.0, &particles_.u, &particles_.v, resampling_shift_time_);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a) divergence_[a] -= particles_.divergence_before_resampling[a];
  assemble_pressure(0.0, 0.0);
  std::fill(particles_.p.begin(), particles_.p.end(), 0.0);  // no warm start: q is not p
  solve_pressure();
  const bool converged = report_.ppe.converged;
  report_.ppe = step_stats;
  if (converged) subtract_pressure_gradient(particles_.p);  // else keep u^n: the step's projection removes it
  particles_.p = flow_pressure;
}

void Integrator::correct_velocity() {
  ScopedStage timer(times_, Stage::operators);
  pressure_gradient(neighbours_, particles_.p, particles_.volume, density_, grad_x_, grad_y_,
                    params_.scheme.pressure_gradient,
                    gradient_correction_->matrices());
  const std::size_t owned = decomposition_.owned();
  if (start_velocity_weight_ > 0) {
    start_u_.assign(particles_.u.begin(), particles_.u.begin() + owned);
    start_v_.assign(particles_.v.begin(), particles_.v.begin() + owned);
  }
  double max_acceleration = 0;
#pragma omp parallel for schedule(static) reduction(max : max_acceleration)
  for (std::size_t a = 0; a < owned; ++a) {
    if (particles_.kind[a] != Kind::fluid) continue;
    particles_.u[a] = u_star_[a] - dt_ * grad_x_[a];
    particles_.v[a] = v_star_[a] - dt_ * grad_y_[a];
    const double fx = visc_x_[a] + state_.body_force - grad_x_[a], fy = visc_y_[a] + gravity_y_ - grad_y_[a];
    max_acceleration = std::max(max_acceleration, std::hypot(fx, fy));
  }
  state_.max_acceleration = decomposition_.max(max_acceleration);
}

void Integrator::measure_quality() {
  const int every = params_.output.quality_interval;
  report_.quality = {};
  if (every <= 0 || (state_.step + 1) % every != 0) return;
  ScopedStage timer(times_, Stage::operators);
  decomposition_.update_ghosts({&particles_.u, &particles_.v});
  velocity_divergence(neighbours_, particles_.u, particles_.v, particles_.volume, corrected_divergence_);
  const int levels = zones_.uniform() ? 0 : zones_.levels() + 1;
  const QualityByLevel measured = kernel_.visit(h_max_, [&](auto kernel) {
    using K = typename decltype(kernel)::kernel_type;
    return isph::measure_quality(neighbours_, particles_, corrected_divergence_,
                                 [](double r, double h) { return ScaledKernel<K>{h}.W(r); }, levels);
  });
  const double scale = h_min_ / params_.physics.bulk_velocity;
  // One group's statistics over all ranks.
  auto reduce = [&](const QualityTotals& q, GroupQuality& r) {
    double sums[4] = {q.fluid, q.kernel_sum, q.kernel_sum2, q.divergence2};
    decomposition_.sum(sums, 4);
    const double n = std::max(sums[0], 1.0), mean = sums[1] / n;
    r.fluid = sums[0];
    r.kernel_sum_min = decomposition_.min(q.kernel_sum_min);
    r.kernel_sum_max = decomposition_.max(q.kernel_sum_max);
    r.kernel_sum_rms = std::sqrt(std::max(sums[2] / n - mean * mean, 0.0));
    r.divergence_rms = std::sqrt(sums[3] / n) * scale;
  };
  QualityReport& r = report_.quality;
  r.measured = true;
  GroupQuality all;
  reduce(measured.all, all);
  r.kernel_sum_min = all.kernel_sum_min;
  r.kernel_sum_max = all.kernel_sum_max;
  r.kernel_sum_rms = all.kernel_sum_rms;
  r.divergence_rms = all.divergence_rms;
  r.min_spacing = std::sqrt(decomposition_.min(measured.all.min_spacing2)) / zones_.spacing(zones_.levels());
  r.divergence_max = decomposition_.max(measured.all.divergence_max) * scale;
  r.levels.assign(measured.level.size(), {});
  for (std::size_t l = 0; l < measured.level.size(); ++l) reduce(measured.level[l], r.levels[l]);
  if (levels > 0) {
    reduce(measured.interface, r.interface);
    double waiting = 0;
    for (std::size_t a = 0; a < decomposition_.owned(); ++a)
      if (particles_.kind[a] == Kind::fluid && particles_.level[a] > zones_.coarsening_level(particles_.x[a], particles_.y[a]))
        waiting += 1;
    r.waiting_merges = decomposition_.sum(waiting);
    // The closest pair from the one rank that holds the global minimum (the highest such rank,
    // so a pair seen on two ranks is counted once).
    const double global = decomposition_.min(measured.all.min_spacing2);
    const bool holds = measured.all.closest_a >= 0 && measured.all.min_spacing2 == global;
    const int holder = static_cast<int>(decomposition_.max(holds ? decomposition_.rank() : -1));
    double pair[6] = {0, 0, 0, 0, 0, 0};
    if (holder == decomposition_.rank()) {
      const std::int32_t a = measured.all.closest_a, b = measured.all.closest_b;
      pair[0] = 0.5 * (particles_.x[a] + particles_.x[b]);
      pair[1] = 0.5 * (particles_.y[a] + particles_.y[b]);
      pair[2] = static_cast<double>(particles_.id[a]);
      pair[3] = static_cast<double>(particles_.id[b]);
      pair[4] = particles_.level[a];
      pair[5] = particles_.level[b];
    }
    decomposition_.sum(pair, 6);
    if (holder < 0) pair[2] = pair[3] = pair[4] = pair[5] = -1;
    r.closest_x = pair[0];
    r.closest_y = pair[1];
    r.closest_id_a = pair[2];
    r.closest_id_b = pair[3];
    r.closest_level_a = pair[4];
    r.closest_level_b = pair[5];
  }
}

void Integrator::move_particles() {
  const std::size_t owned = decomposition_.owned();
  const double w = start_velocity_weight_;
  // With w = 0 the start velocities are not kept: read u^{n+1} in their place (weight 0).
  const std::vector<double>& start_u = w > 0 ? start_u_ : particles_.u;
  const std::vector<double>& start_v = w > 0 ? start_v_ : particles_.v;
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a) {
    if (particles_.kind[a] != Kind::fluid) continue;
    const double u = (1 - w) * particles_.u[a] + w * start_u[a];
    const double v = (1 - w) * particles_.v[a] + w * start_v[a];
    particles_.x[a] = channel_.box.wrap_x(particles_.x[a] + dt_ * u);
    particles_.y[a] += dt_ * v;
  }
}

void Integrator::move_from_step_start() {
  const std::size_t owned = decomposition_.owned();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a) {
    if (particles_.kind[a] != Kind::fluid) continue;
    particles_.x[a] = channel_.box.wrap_x(start_x_[a] + dt_ * half_u_[a]);
    particles_.y[a] = start_y_[a] + dt_ * half_v_[a];
  }
}

void Integrator::shift_particles() {
  ScopedStage timer(times_, Stage::operators);
  if (shifting_->moves_particles())
    decomposition_.update_ghosts({&particles_.x, &particles_.y, &particles_.u, &particles_.v});
  shifting_->shift(neighbours_, channel_.box, report_.max_speed, dt_, particles_, shifting_matrices_);
}


}  // namespace isph
