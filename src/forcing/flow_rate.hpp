// Constant flow rate (paper section 3.1): the body force F_e is set every step so that the
// bulk velocity U_b = Q/H stays at U0. Q/H is measured as the volume integral of u over the
// channel divided by its area H L: sum_fluid u_a V_a / (H L). Walls and the body carry u = 0, so
// this is exactly the cross-section flow rate averaged along x (incompressibility makes Q
// independent of x), and it is not the plain particle mean, which is larger by
// H L / sum_fluid V_a.
#pragma once
#include <cmath>
#include <vector>

#include "particles/particle_store.hpp"

namespace isph {

/// This rank's part of U_b = sum_fluid u_a V_a / (H L): the first `count` particles.
double bulk_velocity(const ParticleStore& particles, const std::vector<double>& u,
                     double channel_area, std::size_t count);
/// This rank's part of the fluid volume sum_fluid V_a: the first `count` particles.
double fluid_volume(const ParticleStore& particles, std::size_t count);

class FlowRateControl {
public:
  /// `fluid_fraction` = sum_fluid V_a / (H L): how much a uniform acceleration moves U_b.
  FlowRateControl(double target_bulk_velocity, double fluid_fraction)
      : target_(target_bulk_velocity), fluid_fraction_(fluid_fraction) {}
  /// F_e that brings U_b from `bulk_before_forcing` to the target at time t + dt.
  double body_force(double bulk_before_forcing, double t, double dt) const {
    return (target(t + dt) - bulk_before_forcing) / (dt * fluid_fraction_);
  }
  /// U0, reached smoothly over `ramp_time` (U0 sin^2(pi t / 2 t_ramp)) so that a start does not
  /// produce an impulsive pressure field.
  double target(double t) const {
    if (t >= ramp_time_) return target_;
    const double s = std::sin(0.5 * M_PI * t / ramp_time_);
    return target_ * s * s;
  }
  void set_ramp_time(double t) { ramp_time_ = t; }

private:
  double target_, fluid_fraction_;
  double ramp_time_ = 0;
};

}  // namespace isph
