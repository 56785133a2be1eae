// The time error of scheme.time_integration at fixed particles: the start-up of channel flow
// (H = 3, periodic length 4, nu = 0.05, dr = 0.1), from rest under a smooth flow-rate ramp
// (ramp_time 0.5), run to t = 0.4 at fixed dt (time.dt_max below every limit of Eq. 14) with dt,
// dt/2 and dt/4. The observable is the velocity field smoothed over the particles at fixed probe
// points (a Gaussian of width 0.2), so that it measures the flow and not the particles' own
// positions; its change from dt to dt/2 is the time error at dt, and the ratio of two successive
// changes gives the observed order. No shifting (its move per step is a first-order term of its
// own) and a tight PPE tolerance, so that the change is the integrator's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "time/simulation.hpp"

using namespace isph;

namespace {
constexpr double t_end = 0.4;
constexpr double length = 4.0;    // the periodic length
constexpr double smoothing = 0.2; // Gaussian width of the probes

using Field = std::vector<std::pair<double, double>>;  // (u, v) at the probes

// The smoothed fluid velocity at probes 0.25 apart over the channel at t_end, from a run with
// fixed dt and `keys`; probes within `clear_of_centre` of (0, 0) (a body's) are left out.
Field smoothed_velocity_at_end(double dt, const std::vector<std::string>& keys, double clear_of_centre = 0) {
  std::vector<std::string> all = {"geometry.body=none",          "geometry.channel_height=3",
                                  "geometry.upstream_length=1.5", "geometry.downstream_length=2.5",
                                  "geometry.dr=0.1",             "physics.reynolds=20",
                                  "time.initial_velocity=rest",  "time.ramp_time=0.5",
                                  "time.cfl=0.9",                "time.dt_max=" + std::to_string(dt),
                                  "time.t_end=" + std::to_string(t_end), "scheme.scheme=modern",
                                  "scheme.shifting=none",        "ppe.tolerance=1e-11"};
  all.insert(all.end(), keys.begin(), keys.end());
  Simulation sim(default_parameters(all), MPI_COMM_WORLD);
  std::int64_t steps = 0;
  while (sim.time() < t_end - 1e-12) {
    if (const auto problem = sim.step()) {
      ADD_FAILURE() << *problem;
      return {};
    }
    ++steps;
  }
  EXPECT_EQ(steps, std::lround(t_end / dt)) << "dt was not the fixed one";
  const ParticleStore& s = sim.particles();
  Field field;
  for (double x0 = -1.5; x0 < 2.5; x0 += 0.25)
    for (double y0 = -1.25; y0 <= 1.25 + 1e-9; y0 += 0.25) {
      if (std::hypot(x0, y0) < clear_of_centre) continue;
      double su = 0, sv = 0, sw = 0;
      for (std::size_t a = 0; a < s.size(); ++a) {
        if (s.kind[a] != Kind::fluid) continue;
        double dx = s.x[a] - x0;
        dx -= length * std::round(dx / length);
        const double dy = s.y[a] - y0;
        const double w = s.volume[a] * std::exp(-(dx * dx + dy * dy) / (smoothing * smoothing));
        su += w * s.u[a];
        sv += w * s.v[a];
        sw += w;
      }
      field.emplace_back(su / sw, sv / sw);
    }
  return field;
}

double largest_difference(const Field& one, const Field& two) {
  if (one.size() != two.size() || one.empty()) return 1e9;
  double worst = 0;
  for (std::size_t k = 0; k < one.size(); ++k)
    worst = std::max(worst, std::hypot(one[k].first - two[k].first, one[k].second - two[k].second));
  return worst;
}

struct TimeError {
  double at_dt = 0, at_half_dt = 0;  // largest change of the smoothed field, dt -> dt/2 and dt/2 -> dt/4
  double order() const { return std::log2(at_dt / at_half_dt); }
};

TimeError time_error(const std::vector<std::string>& keys) {
  const double dt = 0.008;
  const Field a = smoothed_velocity_at_end(dt, keys), b = smoothed_velocity_at_end(dt / 2, keys),
              c = smoothed_velocity_at_end(dt / 4, keys);
  return {largest_difference(a, b), largest_difference(b, c)};
}
}  // namespace

// Explicit Euler (Eqs. 5-9) is first order. The midpoint rule must have a much smaller error at
// the same dt (printed: 1.3e-5 against 6.5e-4 U0 at dt = 0.008; its observed order here is 0.8,
// not 2: a first-order remainder with a fiftieth of Euler's coefficient, doc/accuracy_studies.md).
// With the viscous term of u^n in its second stage the rule fails the ratio (its change is then
// Euler's, 6.6e-4).
TEST(TimeIntegration, MidpointRuleHasASmallerTimeError) {
  const TimeError euler = time_error({"scheme.time_integration=euler"});
  const TimeError midpoint = time_error({"scheme.time_integration=midpoint"});
  std::printf("channel start-up, change of the smoothed velocity from dt to dt/2 (dt = 0.008, 0.004): "
              "Euler %.3e, %.3e (order %.2f); midpoint %.3e, %.3e (order %.2f)\n",
              euler.at_dt, euler.at_half_dt, euler.order(), midpoint.at_dt, midpoint.at_half_dt, midpoint.order());
  EXPECT_GT(euler.order(), 0.8);
  EXPECT_LT(euler.order(), 1.3);
  EXPECT_LT(midpoint.at_dt, 0.1 * euler.at_dt);
  EXPECT_LT(midpoint.at_half_dt, 0.1 * euler.at_half_dt);
  EXPECT_GT(midpoint.order(), 0.5);
}

// The same start-up past the circle (centred, D = 1): the body brings a first-order time error
// thirty times the empty channel's that the midpoint rule hardly lowers (doc/accuracy_studies.md,
// "The midpoint rule"). Half of it is the approximate projection's: ppe.projection_sweeps = 3
// must take at least 40 % off the change from dt to dt/2 at the probes 0.25 D and more from the
// surface (printed: 4.55e-3 against 1.18e-2 U0).
TEST(TimeIntegration, ProjectionSweepsLowerTheBodysTimeError) {
  const double dt = 0.008;
  auto change = [&](const std::vector<std::string>& keys) {
    std::vector<std::string> with_body = {"geometry.body=circle", "geometry.diameter=1"};
    with_body.insert(with_body.end(), keys.begin(), keys.end());
    return largest_difference(smoothed_velocity_at_end(dt, with_body, 0.75),
                              smoothed_velocity_at_end(dt / 2, with_body, 0.75));
  };
  const double plain = change({}), swept = change({"ppe.projection_sweeps=3"});
  std::printf("start-up past the circle, change of the smoothed velocity from dt = 0.008 to 0.004: %.3e, "
              "with 3 projection sweeps %.3e\n", plain, swept);
  EXPECT_LT(swept, 0.6 * plain);
}

// The steps end on t_end without a jump in dt (Integrator::choose_time_step): the pressure of
// Eq. 7 carries the divergence a step removes over dt, so a step much shorter than the one
// before, a sliver left at t_end, spikes that step's pressure drag. The circle at D/10 from the
// Poiseuille start at a fixed step (time.dt_max below Eq. 14's limits): a free run of 30 steps,
// then a run whose t_end lies half a step past the free run's 25th step. It must take 26 equal
// steps (not 25 and a half one), and its last Cd must be the free run's at that time (its rows
// interpolated) to 1 %.
TEST(TimeIntegration, LastStepsEndTheRunWithoutAJumpInDt) {
  const double dt = 0.005;
  const std::vector<std::string> keys = {"geometry.dr=0.1", "scheme.scheme=modern", "time.dt_max=0.005"};
  std::vector<StepReport> free_steps;
  {
    Simulation sim(default_parameters(keys), MPI_COMM_WORLD);
    for (int k = 0; k < 30; ++k) {
      if (auto problem = sim.step()) FAIL() << *problem;
      free_steps.push_back(sim.last_step());
      ASSERT_NEAR(free_steps.back().dt, dt, 1e-15);
    }
  }
  auto run_to = [&](double t_end, std::vector<StepReport>& steps) {
    char t_end_key[64];
    std::snprintf(t_end_key, sizeof t_end_key, "time.t_end=%.17g", t_end);
    std::vector<std::string> ending = keys;
    ending.push_back(t_end_key);
    Simulation sim(default_parameters(ending), MPI_COMM_WORLD);
    while (sim.time() < t_end * (1 - 1e-12)) {
      if (auto problem = sim.step()) FAIL() << *problem;
      steps.push_back(sim.last_step());
      ASSERT_LT(steps.size(), 40u);
    }
  };
  const double t_end = free_steps[24].t + 0.5 * dt;
  std::vector<StepReport> steps;
  run_to(t_end, steps);
  ASSERT_EQ(steps.size(), 26u);
  EXPECT_NEAR(steps.back().t, t_end, 1e-12);
  for (const StepReport& r : steps) EXPECT_NEAR(r.dt, t_end / 26, 1e-12 * dt);
  // The free run's Cd at t_end, between its rows 25 and 26.
  const StepReport &a = free_steps[24], &b = free_steps[25];
  const double free_cd = 0.5 * (a.body_coefficients.x() + b.body_coefficients.x());
  std::printf("26 steps of %.6f to t_end; last Cd %.4f, the free run's there %.4f (rows %.4f, %.4f)\n",
              steps.back().dt, steps.back().body_coefficients.x(), free_cd, a.body_coefficients.x(),
              b.body_coefficients.x());
  EXPECT_NEAR(steps.back().body_coefficients.x(), free_cd, 0.01 * std::fabs(free_cd));
}
