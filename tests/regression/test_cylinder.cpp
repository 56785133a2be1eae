// A short cylinder run in a shortened channel: conservation of mass and flow rate, no fluid in
// the walls, the time-averaged drag and lift against a stored baseline, and drag independent of
// the free pressure level; the shift's Taylor-term gradient reaching the run.
//
// The baseline (tests/regression/baselines/cylinder_short.txt) holds the mean Cd and Cl over
// steps 150-200 as this code computed them. Any change of the numerics moves them by more than
// the tolerance below; a change that is meant to do so regenerates the file on purpose with
//   ISPH_UPDATE_BASELINES=1 build/tests/isph_tests --gtest_filter=Cylinder.*
// and says why in its commit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include "diagnostics/forces.hpp"
#include "input/parameters.hpp"
#include "time/simulation.hpp"

using namespace isph;

namespace {
// The shipped circle case (input/circle_re20.nml) in a channel shortened to L_D = 7.
Parameters short_cylinder(const std::vector<std::string>& extra = {}) {
  std::vector<std::string> o = {"geometry.downstream_length=7"};
  o.insert(o.end(), extra.begin(), extra.end());
  return load_parameters(ISPH_SOURCE_DIR "/input/circle_re20.nml", o);
}
}  // namespace

TEST(Cylinder, ShortRunConservesMassAndFlowRateAndKeepsFluidOutOfWalls) {
  Simulation sim(short_cylinder(), MPI_COMM_WORLD);
  const std::size_t fluid = sim.particles().count(Kind::fluid);
  double cd_sum = 0, cl_sum = 0;
  int samples = 0;
  for (int step = 0; step < 200; ++step) {
    const auto problem = sim.step();
    ASSERT_FALSE(problem.has_value()) << *problem;
    const StepReport& r = sim.last_step();
    if (step > 20) {
      EXPECT_NEAR(r.bulk_velocity, 1.0, 0.02) << "step " << step;
    }
    if (step >= 150) {
      cd_sum += r.body_coefficients.x();
      cl_sum += r.body_coefficients.y();
      ++samples;
    }
  }
  EXPECT_EQ(sim.particles().count(Kind::fluid), fluid);  // every particle keeps its mass
  const auto& s = sim.particles();
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.kind[a] != Kind::fluid) continue;
    ASSERT_LT(std::fabs(s.y[a]), 2.5);
    ASSERT_GT(std::hypot(s.x[a], s.y[a]), 0.5);
  }
  const double cd = cd_sum / samples, cl = cl_sum / samples;
  ASSERT_TRUE(std::isfinite(cd));
  const std::string baseline = ISPH_SOURCE_DIR "/tests/regression/baselines/cylinder_short.txt";
  if (std::getenv("ISPH_UPDATE_BASELINES")) {
    std::ofstream out(baseline);
    out << std::setprecision(17) << "cd_mean = " << cd << "\ncl_mean = " << cl << "\n";
    GTEST_SKIP() << "wrote " << baseline;
  }
  std::ifstream in(baseline);
  ASSERT_TRUE(in) << "no baseline " << baseline;
  std::string key, equals;
  double cd_base = 0, cl_base = 0;
  in >> key >> equals >> cd_base >> key >> equals >> cl_base;
  // Round-off of a different compiler or thread count stays below 1e-9 over these 200 steps
  // (sums are thread-count independent); 1e-7 of Cd catches any change of the scheme.
  EXPECT_NEAR(cd, cd_base, 1e-7 * std::fabs(cd_base));
  EXPECT_NEAR(cl, cl_base, 1e-7 * std::fabs(cd_base));
}

TEST(Cylinder, DragDoesNotDependOnThePressureLevel) {
  // The paper's symmetric gradient (Eq. 10), where the level matters most to the dynamics.
  Simulation sim(short_cylinder({"scheme.pressure_gradient=symmetric"}), MPI_COMM_WORLD);
  for (int step = 0; step < 30; ++step) ASSERT_FALSE(sim.step().has_value());
  const WallForce before = sim.level_free_body_force();
  for (double& p : sim.particles().p) p += 123.0;
  const WallForce after = sim.level_free_body_force();
  EXPECT_NEAR(after.x(), before.x(), 1e-9 * std::fabs(before.x()));
  EXPECT_NEAR(after.y(), before.y(), 1e-9 * std::fabs(before.x()));
  EXPECT_GT(std::fabs(before.x()), 0.1);
}

// scheme.shifting_gradient reaches the shift: the corrected Taylor term moves the run's
// velocities off the plain one's (it would not, were the run's matrices not passed on), by a
// small amount (the two gradients differ by the disorder's error, a share of a shift that is
// itself a fraction of a spacing).
TEST(Cylinder, ShiftingGradientChoiceReachesTheTaylorTerm) {
  Simulation plain(short_cylinder({"scheme.scheme=modern"}), MPI_COMM_WORLD);
  Simulation corrected(short_cylinder({"scheme.scheme=modern", "scheme.shifting_gradient=corrected"}), MPI_COMM_WORLD);
  for (int step = 0; step < 30; ++step) {
    ASSERT_FALSE(plain.step().has_value());
    ASSERT_FALSE(corrected.step().has_value());
  }
  const ParticleStore &a = plain.particles(), &b = corrected.particles();
  ASSERT_EQ(a.size(), b.size());
  std::vector<std::size_t> index_of_id(b.size());  // the runs' cell sorts may order them apart
  for (std::size_t i = 0; i < b.size(); ++i) index_of_id.at(b.id[i]) = i;
  double largest = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = index_of_id.at(a.id[i]);
    if (a.kind[i] == Kind::fluid) largest = std::max(largest, std::hypot(a.u[i] - b.u[j], a.v[i] - b.v[j]));
  }
  std::printf("largest velocity difference after 30 steps, corrected against plain Taylor term: %.3e U0\n", largest);
  EXPECT_GT(largest, 1e-9);
  EXPECT_LT(largest, 0.05);
}
