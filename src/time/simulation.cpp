#include "time/simulation.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "diagnostics/health.hpp"
#include "diagnostics/quality.hpp"
#include "io/output.hpp"
#include "sph/displaced_divergence.hpp"
#include "sph/kernels.hpp"
#include "util/parallel.hpp"
#include "util/stop_request.hpp"

namespace isph {

namespace {
double support_radius(const Parameters& p) {
  return kernel_support_over_h(p.scheme.kernel) * p.smoothing_length();
}

SamplingGrid sampling_grid(const Parameters& p, const DomainBox& box) {
  const double spacing = p.sampling.spacing > 0 ? p.sampling.spacing : p.geometry.dr;
  const double half = 0.5 * p.geometry.channel_height;
  return make_sampling_grid(spacing, std::max(p.sampling.x_min, box.x_min),
                            std::min(p.sampling.x_max, box.x_min + box.length_x * (1 - 1e-12)),
                            -half, half);
}

double fluid_fraction(const ParticleStore& s, double volume, double area) {
  return static_cast<double>(s.count(Kind::fluid)) * volume / area;
}
}  // namespace

Simulation::Simulation(const Parameters& params, MPI_Comm comm)
    : params_(params),
      comm_(comm),
      channel_(build_channel(params)),
      particles_(channel_.particles),
      decomposition_(comm, channel_.box, support_radius(params), channel_.particles),
      cells_(channel_.box, support_radius(params)),
      viscous_(make_viscous_term(params.scheme.viscous, params.kinematic_viscosity(),
                                 params.geometry.dr * params.geometry.dr,
                                 params.scheme.eta2_factor * params.smoothing_length() *
                                     params.smoothing_length())),
      wall_pressure_(make_wall_pressure_rule(params.scheme.wall_pressure)),
      wall_velocity_(make_wall_velocity_rule(params.scheme.wall_velocity)),
      gradient_correction_(make_gradient_correction(params.scheme.gradient_correction)),
      laplacian_correction_(make_gradient_correction(params.scheme.laplacian_correction)),
      shifting_(make_shifting({params.scheme.shifting, params.scheme.shifting_coefficient,
                               params.scheme.fickian_coefficient, params.scheme.kernel,
                               params.smoothing_length(), params.geometry.dr})),
      pressure_solver_(comm, params.ppe),
      flow_control_(params.physics.bulk_velocity,
                    fluid_fraction(channel_.particles, params.geometry.dr * params.geometry.dr,
                                   params.geometry.channel_height * params.domain_length())),
      steady_(params.steady.window, params.steady.tolerance, params.steady.t_min,
              params.physics.bulk_velocity),
      sampler_(params.sampling, channel_.box, sampling_grid(params, channel_.box),
               params.scheme.kernel, params.smoothing_length(),
               params.geometry.dr * params.geometry.dr) {
  volume_ = params.geometry.dr * params.geometry.dr;
  density_ = params.physics.density;
  mass_ = density_ * volume_;
  nu_ = params.kinematic_viscosity();
  start_velocity_weight_ = params.scheme.position_update == "mean_velocity" ? 0.5 : 0.0;
  divergence_shift_ = params.scheme.divergence_positions == "end"        ? 1.0
                      : params.scheme.divergence_positions == "midpoint" ? 0.5
                                                                         : 0.0;
  h_ = params.smoothing_length();
  eta2_ = params.scheme.eta2_factor * h_ * h_;
  channel_area_ = params.geometry.channel_height * params.domain_length();
  flow_control_.set_ramp_time(params.time.ramp_time);
  if (params.restart.file.empty()) {
    if (params.time.initial_velocity == "interpolated") {
      initial_field_ = interpolate_initial_field(params.time.initial_velocity_file, params, channel_);
      body_force_ = initial_field_->body_force;
    } else {
      set_initial_velocity();
    }
    next_snapshot_time_ = 0;
    next_restart_time_ = params.output.restart_interval;
  } else {
    restore(read_restart(params.restart.file));
  }
  global_fluid_ = particles_.count(Kind::fluid);
  global_edge_ = particles_.count(Kind::edge);
  global_dummy_ = particles_.count(Kind::dummy);
  decomposition_.keep_owned(particles_);
}

Simulation::~Simulation() = default;

void Simulation::set_initial_velocity() {
  const double half_h = 0.5 * channel_.height;
  for (std::size_t a = 0; a < particles_.size(); ++a) {
    particles_.u[a] = particles_.v[a] = particles_.p[a] = 0;
    if (particles_.kind[a] != Kind::fluid || params_.time.initial_velocity == "rest") continue;
    const double eta = particles_.y[a] / half_h;  // plane Poiseuille profile of bulk U0
    particles_.u[a] = 1.5 * params_.physics.bulk_velocity * (1 - eta * eta);
  }
}

void Simulation::restore(const RestartState& st) {
  const ParticleStore& built = channel_.particles;
  if (st.particles.size() != built.size() ||
      st.particles.count(Kind::fluid) != built.count(Kind::fluid) ||
      st.particles.count(Kind::edge) != built.count(Kind::edge))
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
  particles_ = st.particles;
  for (std::size_t a = 0; a < particles_.size(); ++a) {
    particles_.partner_id[a] = partner_of_id.at(particles_.id[a]);
    particles_.owner_weight[a] = owner_weight_of_id.at(particles_.id[a]);
  }
  particles_.refresh_owner_indices();
  time_ = st.time;
  step_ = st.step;
  body_force_ = st.body_force;
  max_acceleration_ = st.max_acceleration;
  next_snapshot_time_ = st.next_snapshot_time;
  snapshot_index_ = st.snapshot_index;
  next_restart_time_ = st.next_restart_time;
  wall_before_ = st.wall_seconds;
  steady_.restore(st.steady_history);
  sampler_.restore(st.sampling_blocks);
}

RestartState Simulation::checkpoint() {
  pressure_solver_.invalidate();
  return restart_state();
}

RestartState Simulation::restart_state() {
  RestartState st;
  st.particles = decomposition_.gather(particles_);
  st.time = time_;
  st.step = step_;
  st.body_force = body_force_;
  st.max_acceleration = max_acceleration_;
  st.next_snapshot_time = next_snapshot_time_;
  st.snapshot_index = snapshot_index_;
  st.next_restart_time = next_restart_time_;
  st.wall_seconds = wall_before_ + (leg_start_wtime_ < 0 ? 0 : omp_get_wtime() - leg_start_wtime_);
  st.steady_history = steady_.samples();
  st.sampling_blocks = sampler_.blocks();
  return st;
}

// ---------------------------------------------------------------------------------------------
// The step.

std::optional<std::string> Simulation::step() {
  decomposition_.drop_ghosts(particles_);
  before_step_ = particles_;
  const ParticleStore& before = before_step_;
  const double body_force_before = body_force_, max_acceleration_before = max_acceleration_;
  auto undo = [&](const std::string& message) {
    particles_ = before;
    decomposition_.adopt(particles_);
    pressure_solver_.invalidate();  // its numbering may belong to a migration undone here
    body_force_ = body_force_before;
    max_acceleration_ = max_acceleration_before;
    std::ostringstream msg;
    msg << "blow-up in step " << step_ + 1 << " (t = " << time_ << " -> " << time_ + dt_
        << "): " << message;
    return std::optional<std::string>(msg.str());
  };

  exchange_halo();
  find_neighbours();
  choose_time_step();
  predict_velocity();
  assemble_pressure();
  solve_pressure();
  if (!report_.ppe.converged) {
    std::ostringstream msg;
    msg << "pressure solve did not converge (" << report_.ppe.iterations
        << " iterations, relative residual " << report_.ppe.relative_residual << ")";
    return undo(msg.str());
  }
  measure_forces();
  correct_velocity();
  measure_quality();
  move_particles();
  shift_particles();
  time_ += dt_;
  ++step_;

  report_.t = time_;
  report_.dt = dt_;
  report_.body_force = body_force_;
  report_.bulk_velocity = decomposition_.sum(
      bulk_velocity(particles_, particles_.u, volume_, channel_area_, decomposition_.owned()));
  const HealthLimits limits{params_.stability.max_speed_factor * params_.physics.bulk_velocity,
                            0.5 * channel_.height,
                            params_.stability.penetration_depth * params_.geometry.dr,
                            channel_.body.get()};
  if (auto problem = decomposition_.first_message(check_health(particles_, limits, decomposition_.owned()))) {
    time_ -= dt_;
    --step_;
    return undo(*problem);
  }
  return std::nullopt;
}

void Simulation::exchange_halo() {
  ScopedStage timer(times_, Stage::neighbours);
  // A new AMG hierarchy is the one moment the hypre row partition may change: particles that
  // drifted into another slab move rank then, and the rows are renumbered in cell order.
  const bool local_due = pressure_solver_.rebuild_due(pressure_system_.rows());
  const bool renumber = decomposition_.any(local_due);
  if (renumber && !local_due) pressure_solver_.invalidate();
  if (renumber) decomposition_.migrate(particles_);
  if (step_ % params_.time.sort_interval == 0) {
    cells_.bin(particles_.x, particles_.y);
    particles_.reorder(cells_.sorted_order());
  }
  number_unknowns(particles_, decomposition_.owned(), renumber, comm_, pressure_system_,
                  wall_pressure_->extrapolates());
  decomposition_.exchange_ghosts(particles_, pressure_system_.column_of);
}

void Simulation::find_neighbours() {
  ScopedStage timer(times_, Stage::neighbours);
  cells_.bin(particles_.x, particles_.y);
  build_neighbour_list(cells_, channel_.box, particles_.x, particles_.y, support_radius(params_),
                       neighbours_, decomposition_.owned());
  const bool stencil = wall_pressure_->extrapolates() || wall_velocity_->computes();
  with_kernel(params_.scheme.kernel, h_, [&](auto kernel) {
    fill_kernel_gradients(kernel, neighbours_);
    if (stencil)
      build_wall_stencil(neighbours_, particles_, [&](double r) { return kernel.W(r); },
                         [&](Wall w, double x, double y) { return channel_.distance_to_wall(w, x, y); },
                         wall_stencil_);
  });
  gradient_correction_->update(neighbours_, volume_);
  if (!gradient_correction_->matrices()) laplacian_correction_->update(neighbours_, volume_);
}

void Simulation::choose_time_step() {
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
  double dt = std::min(params_.time.cfl * h_ / speed, params_.time.visc_coeff * h_ * h_ / nu_);
  if (max_acceleration_ > 0) dt = std::min(dt, params_.time.force_coeff * std::sqrt(h_ / max_acceleration_));
  dt = std::min(dt, params_.time.dt_max);
  const double remaining = params_.time.t_end - time_;
  if (remaining > 0 && remaining < dt * (1 + 1e-9)) dt = remaining;
  dt_ = dt;
}

void Simulation::predict_velocity() {
  ScopedStage timer(times_, Stage::operators);
  const std::size_t owned = decomposition_.owned();
  if (wall_velocity_->computes()) {
    viscous_u_ = particles_.u;
    viscous_v_ = particles_.v;
    wall_velocity_->wall_velocities(wall_stencil_, particles_.u, particles_.v, viscous_u_, viscous_v_);
    decomposition_.update_ghosts({&viscous_u_, &viscous_v_});
  }
  viscous_->accelerations(neighbours_, particles_.kind, viscous_u(), viscous_v(), visc_x_, visc_y_);
  u_star_.resize(particles_.size());
  v_star_.resize(particles_.size());
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a) {
    const bool fluid = particles_.kind[a] == Kind::fluid;
    u_star_[a] = fluid ? particles_.u[a] + dt_ * visc_x_[a] : 0.0;
    v_star_[a] = fluid ? particles_.v[a] + dt_ * visc_y_[a] : 0.0;
  }
  body_force_ = flow_control_.body_force(
      decomposition_.sum(bulk_velocity(particles_, u_star_, volume_, channel_area_, owned)), time_, dt_);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < owned; ++a)
    if (particles_.kind[a] == Kind::fluid) u_star_[a] += dt_ * body_force_;
  decomposition_.update_ghosts({&u_star_, &v_star_});
}

void Simulation::assemble_pressure() {
  ScopedStage timer(times_, Stage::ppe_assembly);
  if (divergence_shift_ > 0)
    with_kernel(params_.scheme.kernel, h_, [&](auto kernel) {
      displaced_velocity_divergence(kernel, neighbours_, u_star_, v_star_, divergence_shift_ * dt_,
                                    volume_, gradient_correction_->matrices() != nullptr, divergence_);
    });
  else
    velocity_divergence(neighbours_, u_star_, v_star_, volume_, divergence_, gradient_correction_->matrices());
  wall_pressure_->offsets(particles_, body_force_, density_, dummy_offset_);
  PressureOptions options;
  // Both corrections renormalised: the gradient's matrices serve the Laplacian too.
  if (laplacian_correction_->matrices())
    options.laplacian_correction = gradient_correction_->matrices() ? gradient_correction_->matrices()
                                                                    : laplacian_correction_->matrices();
  if (wall_pressure_->extrapolates()) {
    options.wall_stencil = &wall_stencil_;
    options.body_force_x = body_force_;
    // About the diagonal of a Laplacian row: 2 V / rho sum_b |F_ab| ~ 4 pi W(0) / rho.
    options.wall_row_scale = with_kernel(params_.scheme.kernel, h_, [&](auto kernel) {
      return 4 * M_PI * kernel.W(0) / density_;
    });
  }
  // Rows numbered in exchange_halo (storage order when a new AMG hierarchy is due, kept
  // while the hierarchy is reused).
  assemble_pressure_system(neighbours_, particles_, divergence_, dummy_offset_, dt_, volume_,
                           density_, eta2_, channel_.pressure_reference_id, pressure_system_, options);
}

void Simulation::solve_pressure() {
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
  if (params_.scheme.pressure_level == "minimum_zero") {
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

WallForce Simulation::level_free_body_force() const {
  if (!channel_.body) return {};
  const PressureTotal edges = edge_pressure_total(particles_, Wall::body, decomposition_.owned());
  double total[2] = {edges.sum, edges.count};
  decomposition_.sum(total, 2);
  const double level = total[1] > 0 ? total[0] / total[1] : 0.0;
  return summed_over_ranks(decomposition_, wall_force(neighbours_, particles_, Wall::body, *viscous_,
                                                      {mass_, volume_, density_}, level,
                                                      viscous_u(), viscous_v()));
}

void Simulation::measure_forces() {
  ScopedStage timer(times_, Stage::operators);
  const ForceScales scales{mass_, volume_, density_};
  report_.body = report_.plates = report_.body_coefficients = {};
  if (channel_.body) {
    const WallForce f = level_free_body_force();
    const double c = 2.0 / (density_ * params_.physics.bulk_velocity * params_.physics.bulk_velocity *
                            params_.geometry.diameter);
    report_.body_coefficients = {c * f.pressure_x, c * f.pressure_y, c * f.viscous_x, c * f.viscous_y};
  }
  if (params_.output.momentum_budget) {
    if (channel_.body)
      report_.body = summed_over_ranks(
          decomposition_, wall_force(neighbours_, particles_, Wall::body, *viscous_, scales, 0,
                                     viscous_u(), viscous_v()));
    const WallForce bottom = summed_over_ranks(
        decomposition_, wall_force(neighbours_, particles_, Wall::bottom_plate, *viscous_, scales, 0,
                                   viscous_u(), viscous_v()));
    const WallForce top = summed_over_ranks(
        decomposition_, wall_force(neighbours_, particles_, Wall::top_plate, *viscous_, scales, 0,
                                   viscous_u(), viscous_v()));
    report_.plates = {bottom.pressure_x + top.pressure_x, bottom.pressure_y + top.pressure_y,
                      bottom.viscous_x + top.viscous_x, bottom.viscous_y + top.viscous_y};
  }
}

void Simulation::correct_velocity() {
  ScopedStage timer(times_, Stage::operators);
  pressure_gradient(neighbours_, particles_.p, volume_, density_, grad_x_, grad_y_,
                    params_.scheme.pressure_gradient == "symmetric" ? GradientForm::symmetric
                                                                    : GradientForm::difference,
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
    const double fx = visc_x_[a] + body_force_ - grad_x_[a], fy = visc_y_[a] - grad_y_[a];
    max_acceleration = std::max(max_acceleration, std::hypot(fx, fy));
  }
  max_acceleration_ = decomposition_.max(max_acceleration);
}

void Simulation::measure_quality() {
  const int every = params_.output.quality_interval;
  report_.quality = {};
  if (every <= 0 || (step_ + 1) % every != 0) return;
  ScopedStage timer(times_, Stage::operators);
  decomposition_.update_ghosts({&particles_.u, &particles_.v});
  velocity_divergence(neighbours_, particles_.u, particles_.v, volume_, corrected_divergence_);
  QualityTotals q = with_kernel(params_.scheme.kernel, h_, [&](auto kernel) {
    return isph::measure_quality(neighbours_, particles_, corrected_divergence_, volume_, kernel.W(0),
                           [&](double r) { return kernel.W(r); });
  });
  double sums[4] = {q.fluid, q.kernel_sum, q.kernel_sum2, q.divergence2};
  decomposition_.sum(sums, 4);
  const double n = std::max(sums[0], 1.0), mean = sums[1] / n;
  const double scale = h_ / params_.physics.bulk_velocity;
  QualityReport& r = report_.quality;
  r.measured = true;
  r.kernel_sum_min = decomposition_.min(q.kernel_sum_min);
  r.kernel_sum_max = decomposition_.max(q.kernel_sum_max);
  r.kernel_sum_rms = std::sqrt(std::max(sums[2] / n - mean * mean, 0.0));
  r.min_spacing = std::sqrt(decomposition_.min(q.min_spacing2)) / params_.geometry.dr;
  r.divergence_rms = std::sqrt(sums[3] / n) * scale;
  r.divergence_max = decomposition_.max(q.divergence_max) * scale;
}

void Simulation::move_particles() {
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

void Simulation::sample_fields() {
  // Rank 0 holds the sampler (the gathered particles); it decides for all.
  const bool root = decomposition_.rank() == 0;
  if (!decomposition_.any(root && sampler_.due(time_))) return;
  ScopedStage timer(times_, Stage::io);
  const ParticleStore& all = decomposition_.gather(particles_);
  if (root) sampler_.sample(all, time_);
}

void Simulation::shift_particles() {
  ScopedStage timer(times_, Stage::operators);
  if (shifting_->moves_particles())
    decomposition_.update_ghosts({&particles_.x, &particles_.y, &particles_.u, &particles_.v});
  shifting_->shift(neighbours_, channel_.box, report_.max_speed, dt_, volume_, particles_);
}

// ---------------------------------------------------------------------------------------------
// The run: output, progress, stopping rules.

namespace {
std::string format_seconds(double s) {
  std::ostringstream out;
  if (s < 120) out << std::fixed << std::setprecision(0) << s << " s";
  else if (s < 7200) out << std::fixed << std::setprecision(1) << s / 60 << " min";
  else out << std::fixed << std::setprecision(1) << s / 3600 << " h";
  return out.str();
}

double peak_memory_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}
}  // namespace

int Simulation::run() {
  // Rank 0 writes every file and line; the others send it their particles when it does.
  const bool root = decomposition_.rank() == 0;
  RunOutput out(params_, root, {step_, snapshot_index_});
  if (root) {
    print_particle_counts(std::cout, params_, global_fluid_, global_edge_, global_dummy_);
    if (decomposition_.distributed()) {
      std::cout << "ranks: " << decomposition_.ranks() << " slabs along x, cuts at";
      for (int r = 1; r < decomposition_.ranks(); ++r) std::cout << " " << decomposition_.slab(r).first;
      std::cout << "\n";
    }
    if (initial_field_)
      std::cout << "initial field: " << initial_field_->source << " (t = " << initial_field_->source_time
                << ", dr = " << initial_field_->source_dr << ") interpolated to "
                << initial_field_->interpolated << " fluid particles, " << initial_field_->at_rest
                << " outside its fluid start at rest\n";
    std::cout << "output: " << out.directory() << std::endl;
  }
  const double start = omp_get_wtime(), t_start = time_;
  leg_start_wtime_ = start;
  double next_progress = start + params_.output.progress_interval;
  const double snapshot_every = params_.output.snapshot_interval;
  auto write_snapshot_if_due = [&] {
    if (snapshot_every <= 0 || time_ < next_snapshot_time_ - 1e-9 * snapshot_every) return;
    ScopedStage timer(times_, Stage::io);
    out.snapshot(decomposition_.gather(particles_), time_, snapshot_index_++);
    while (next_snapshot_time_ <= time_ + 1e-9 * snapshot_every) next_snapshot_time_ += snapshot_every;
  };
  if (params_.restart.file.empty()) write_snapshot_if_due();

  RunEnd end = RunEnd::t_end;
  std::string reason = "reached t_end = " + std::to_string(params_.time.t_end);
  const std::int64_t first_step = step_;
  while (time_ < params_.time.t_end * (1 - 1e-12)) {
    if (params_.time.max_steps > 0 && step_ - first_step >= params_.time.max_steps) {
      end = RunEnd::max_steps;
      reason = "reached max_steps = " + std::to_string(params_.time.max_steps);
      break;
    }
    if (auto problem = step()) {
      if (root)
        std::cerr << "isph: error: " << *problem << "\nisph: the last good state (t = " << time_
                  << ", step " << step_ << ") is in " << out.directory()
                  << "/restart_last_good.h5; no further output was written" << std::endl;
      out.restart(restart_state(), "restart_last_good.h5");
      out.finish("failed: " + *problem, "end = failed\n");
      return 3;
    }
    sample_fields();
    const StepReport& r = report_;
    const WallForce& c = r.body_coefficients;
    steady_.add({time_, c.x(), c.y(), r.bulk_velocity, r.body_force});
    const double elapsed = omp_get_wtime() - start;
    if (step_ % params_.output.force_interval == 0) {
      ScopedStage timer(times_, Stage::io);
      ForceRow row{step_, time_, r.dt, c.x(), c.y(), c.pressure_x, c.viscous_x, c.pressure_y,
                   c.viscous_y, r.body_force, r.bulk_velocity, r.max_speed, r.ppe.iterations,
                   r.ppe.relative_residual, wall_before_ + elapsed, 0, 0, 0, 0};
      if (params_.output.momentum_budget) {
        row.drive_x = r.body_force * mass_ * static_cast<double>(global_fluid_);
        row.body_x = r.body.x();
        row.plates_x = r.plates.x();
        row.budget_residual = (row.drive_x - row.body_x - row.plates_x) / row.drive_x;
      }
      out.force_row(row);
    }
    if (r.quality.measured) {
      ScopedStage timer(times_, Stage::io);
      const QualityReport& q = r.quality;
      out.quality_row(step_, time_, {q.kernel_sum_min, q.kernel_sum_max, q.kernel_sum_rms,
                                     q.min_spacing, q.divergence_rms, q.divergence_max});
    }
    write_snapshot_if_due();
    if (params_.output.restart_interval > 0 && time_ >= next_restart_time_) {
      ScopedStage timer(times_, Stage::io);
      next_restart_time_ += params_.output.restart_interval;
      out.restart(checkpoint());
      if (sampler_.enabled() && root) out.averaged_fields(sampler_.grid(), sampler_.average());
    }
    if (root && omp_get_wtime() >= next_progress) {
      next_progress += params_.output.progress_interval;
      const double eta = (params_.time.t_end - time_) / std::max(time_ - t_start, 1e-300) * elapsed;
      std::cerr << std::setprecision(4) << "t " << time_ << "/" << params_.time.t_end << " step "
                << step_ << " dt " << r.dt << " Cd " << c.x() << " Cl " << c.y() << " ppe "
                << r.ppe.iterations << " elapsed " << format_seconds(elapsed) << " eta "
                << format_seconds(eta) << std::endl;
    }
    if (params_.steady.enabled && steady_.steady(&reason)) {
      end = RunEnd::steady;
      break;
    }
    // The slowest rank's clock decides, so that every rank leaves the loop after the same step.
    if (params_.time.wall_limit > 0 && decomposition_.max(elapsed) >= params_.time.wall_limit) {
      end = RunEnd::wall_limit;
      reason = "reached wall_limit = " + format_seconds(params_.time.wall_limit);
      break;
    }
    // A signal reaches the ranks at different steps (or one rank only); the reduction makes
    // them all stop after this one.
    if (const int signal_number = static_cast<int>(decomposition_.max(stop_signal()))) {
      end = RunEnd::stop_signal;
      reason = std::string("stopped by ") + signal_name(signal_number);
      break;
    }
  }

  {
    ScopedStage timer(times_, Stage::io);
    out.restart(checkpoint());
    if (sampler_.enabled() && root) out.averaged_fields(sampler_.grid(), sampler_.average());
  }
  const double elapsed = decomposition_.max(omp_get_wtime() - start);
  const double memory_mib = decomposition_.sum(peak_memory_mib());
  // What the solver's own arrays hold (all ranks); the rest of the peak is hypre's matrices
  // and AMG hierarchy, MPI and the libraries, and the per-particle work arrays of the step.
  const double mib = 1.0 / (1024.0 * 1024.0);
  const double particles_mib = decomposition_.sum(mib * static_cast<double>(particles_.held_bytes() + before_step_.held_bytes()));
  const double neighbours_mib = decomposition_.sum(mib * static_cast<double>(neighbours_.held_bytes()));
  const double ppe_arrays_mib = decomposition_.sum(
      mib * static_cast<double>(pressure_system_.held_bytes() + pressure_solver_.held_bytes()));
  for (double& s : times_.seconds) s = decomposition_.max(s);
  const std::size_t total_particles = global_fluid_ + global_edge_ + global_dummy_;
  const SteadySample mean = steady_.latest_window_mean();
  const WallForce& c = report_.body_coefficients;
  const std::int64_t steps = step_ - first_step;
  std::ostringstream summary;
  summary << std::setprecision(8);
  summary << "end = "
          << (end == RunEnd::steady        ? "steady"
              : end == RunEnd::t_end       ? "t_end"
              : end == RunEnd::wall_limit  ? "wall_limit"
              : end == RunEnd::stop_signal ? "stop_signal"
                                           : "max_steps")
          << "\nreason = " << reason << "\nt = " << time_ << "\nsteps = " << steps
          << "\nfluid = " << global_fluid_ << "\nedge = " << global_edge_
          << "\ndummy = " << global_dummy_
          << "\ncd_window_mean = " << mean.cd << "\ncl_window_mean = " << mean.cl
          << "\nwindow = " << params_.steady.window << "\ncd = " << c.x() << "\ncl = " << c.y()
          << "\ncd_pressure = " << c.pressure_x << "\ncd_viscous = " << c.viscous_x
          << "\ncl_pressure = " << c.pressure_y << "\ncl_viscous = " << c.viscous_y
          << "\nbody_force = " << report_.body_force << "\nbulk_velocity = " << report_.bulk_velocity
          << "\nwall_seconds = " << elapsed << "\ntotal_steps = " << step_
          << "\ntotal_wall_seconds = " << wall_before_ + elapsed
          << "\nranks = " << decomposition_.ranks()
          << "\nthreads = " << omp_get_max_threads()
          << "\npeak_memory_mib = " << memory_mib << "\nmemory_mib_particles = " << particles_mib
          << "\nmemory_mib_neighbour_list = " << neighbours_mib
          << "\nmemory_mib_ppe_arrays = " << ppe_arrays_mib;
  for (int s = 0; s < static_cast<int>(Stage::count); ++s)
    summary << "\nseconds_per_step_" << stage_names[s] << " = "
            << times_.seconds[s] / std::max<std::int64_t>(steps, 1);
  summary << "\nseconds_per_step = " << elapsed / std::max<std::int64_t>(steps, 1)
          << "\nparticle_steps_per_second = "
          << static_cast<double>(total_particles) * steps / std::max(elapsed, 1e-300) << "\n";
  out.finish("completed: " + reason, summary.str());
  if (!root) return 0;
  std::cout << "isph: " << reason << "\nisph: t = " << time_ << " after " << steps << " steps in "
            << format_seconds(elapsed) << "\n"
            << std::setprecision(5) << "isph: Cd = " << c.x() << " (pressure " << c.pressure_x
            << ", viscous " << c.viscous_x << "), Cl = " << c.y() << "; over the last "
            << params_.steady.window << " time units: Cd = " << mean.cd << ", Cl = " << mean.cl
            << std::endl;
  return 0;
}

}  // namespace isph
