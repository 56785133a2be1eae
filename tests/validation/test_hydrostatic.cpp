// A fluid at rest under gravity (physics.gravity_y) in the closed channel, uniform and across
// refinement zones: the pressure gradient must balance gravity (p = p0 - rho g y), and the
// operators of two sizes at the zone faces must not set up currents. H = 1, g_y = -1, no drive
// (the flow-rate target held at zero by a ramp much longer than the run), t = 0 to 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "time/simulation.hpp"

using namespace isph;

namespace {
struct RestState {
  double max_speed = 0;       // largest |u| of any fluid particle over the run [sqrt(g H)]
  double pressure_error = 0;  // at t = 2: largest |p - p_hydrostatic| over the fluid [rho g H]
  bool ran = false;
};

RestState rest_under_gravity(const std::vector<std::string>& keys) {
  std::vector<std::string> all = {"geometry.body=none", "geometry.channel_height=1", "geometry.upstream_length=0",
                                  "geometry.downstream_length=1.2", "physics.reynolds=10",
                                  "physics.gravity_y=-1", "time.initial_velocity=rest", "time.ramp_time=1e9",
                                  "scheme.scheme=modern", "scheme.shifting=lind2012"};
  all.insert(all.end(), keys.begin(), keys.end());
  Simulation sim(default_parameters(all), MPI_COMM_WORLD);
  RestState r;
  while (sim.time() < 2.0 - 1e-12) {
    if (const auto problem = sim.step()) {
      ADD_FAILURE() << *problem;
      return r;
    }
    const ParticleStore& s = sim.particles();
    for (std::size_t a = 0; a < s.size(); ++a)
      if (s.kind[a] == Kind::fluid) r.max_speed = std::max(r.max_speed, std::hypot(s.u[a], s.v[a]));
  }
  // p0 free (the PPE fixes one level): the volume-weighted mean of p - rho g_y y = p + y.
  const ParticleStore& s = sim.particles();
  double level = 0, volume = 0;
  for (std::size_t a = 0; a < s.size(); ++a)
    if (s.kind[a] == Kind::fluid) level += (s.p[a] + s.y[a]) * s.volume[a], volume += s.volume[a];
  level /= volume;
  for (std::size_t a = 0; a < s.size(); ++a)
    if (s.kind[a] == Kind::fluid) r.pressure_error = std::max(r.pressure_error, std::fabs(s.p[a] + s.y[a] - level));
  r.ran = true;
  return r;
}
}  // namespace

TEST(Hydrostatic, RestStateUnderGravityHoldsAcrossRefinementZones) {
  const std::vector<std::string> one_zone = {"geometry.dr=0.1", "refinement.levels=1", "refinement.level1_x_min=0.3",
                                             "refinement.level1_x_max=0.9", "refinement.level1_y_min=-0.5",
                                             "refinement.level1_y_max=0.5"};
  std::vector<std::string> two_zones = one_zone;
  two_zones[1] = "refinement.levels=2";
  for (const char* key : {"refinement.level2_x_min=0.5", "refinement.level2_x_max=0.7", "refinement.level2_y_min=-0.3",
                          "refinement.level2_y_max=0.3"})
    two_zones.push_back(key);
  const RestState uniform = rest_under_gravity({"geometry.dr=0.1"});
  const RestState uniform_fine = rest_under_gravity({"geometry.dr=0.05"});
  const RestState graded2 = rest_under_gravity(one_zone);
  const RestState graded3 = rest_under_gravity(two_zones);
  const RestState copy_rule = rest_under_gravity({"geometry.dr=0.1", "scheme.wall_pressure=copy_normal"});
  const RestState extrapolated = rest_under_gravity({"geometry.dr=0.1", "scheme.wall_pressure=extrapolated",
                                                     "ppe.amg_relax_type=8"});
  std::printf("Rest under gravity, largest speed over t = 0-2 [sqrt(gH)] / largest pressure error at t = 2 [rho g H]: "
              "uniform H/10 %.2e / %.2e, H/20 %.2e / %.2e; two levels %.2e / %.2e; three levels %.2e / %.2e; "
              "uniform H/10 with copy_normal walls %.2e / %.2e, with extrapolated walls %.2e / %.2e\n",
              uniform.max_speed, uniform.pressure_error, uniform_fine.max_speed, uniform_fine.pressure_error,
              graded2.max_speed, graded2.pressure_error, graded3.max_speed, graded3.pressure_error,
              copy_rule.max_speed, copy_rule.pressure_error, extrapolated.max_speed, extrapolated.pressure_error);
  ASSERT_TRUE(uniform.ran && uniform_fine.ran && graded2.ran && graded3.ran && copy_rule.ran && extrapolated.ran);
  // Uniform: exact to the solver's tolerance (measured 8.6e-10 / 2.1e-9 and 1.2e-7 / 3.6e-6).
  // With the body force counted twice (in the dummies' offsets and in the source) the fluid
  // rose at dt g (0.021 at H/10).
  EXPECT_LT(uniform.max_speed, 1e-6);
  EXPECT_LT(uniform.pressure_error, 1e-5);
  EXPECT_LT(uniform_fine.max_speed, 1e-5);
  EXPECT_LT(uniform_fine.pressure_error, 1e-4);
  // Zone faces: Eq. 13 is not exact for a linear pressure where the neighbourhood mixes two
  // spacings (its first moment), so p bends there and drives weak currents. Measured 1.6e-3 /
  // 7.0e-3 (two levels) and 6.2e-4 / 4.4e-3 (three); bounds twice that.
  EXPECT_LT(graded2.max_speed, 3.2e-3);
  EXPECT_LT(graded2.pressure_error, 1.4e-2);
  EXPECT_LT(graded3.max_speed, 3.2e-3);
  EXPECT_LT(graded3.pressure_error, 1.4e-2);
  // dp/dn = 0 at the walls (the paper's rule) is not the hydrostatic balance: visibly worse.
  EXPECT_GT(copy_rule.max_speed, 100 * uniform.max_speed);
  EXPECT_LT(extrapolated.max_speed, 1e-4);  // measured 1.8e-6 (Adami et al. 2012, f in the wall rows)
  EXPECT_LT(extrapolated.pressure_error, 1e-4);
}
