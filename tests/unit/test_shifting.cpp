// Particle shifting (Xu, Stansby & Laurence 2009; the Fickian law of Lind et al. 2012): no
// shift on a perfect lattice, and on a perturbed lattice the shift makes the particle
// distribution more uniform (smaller spread of the kernel sum) and keeps a uniform velocity
// field unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sph/shifting.hpp"
#include "support/lattice.hpp"

using namespace isph;
using isph::test::PeriodicLattice;

namespace {
double kernel_sum_spread(const ParticleStore& s, const DomainBox& box, double h) {
  ScaledKernel<QuinticSpline> k{h};
  CellList cells(box, k.radius());
  cells.bin(s.x, s.y);
  NeighbourList list;
  build_neighbour_list(cells, box, s.x, s.y, s.h, QuinticSpline::support, list);
  double lo = 1e300, hi = -1e300;
  const double V = 1.0 / s.size();
  for (std::size_t a = 0; a < s.size(); ++a) {
    double sum = V * k.W(0);
    for (auto j = list.offset[a]; j < list.offset[a + 1]; ++j) sum += V * k.W(std::sqrt(list.r2[j]));
    lo = std::min(lo, sum);
    hi = std::max(hi, sum);
  }
  return hi - lo;
}

std::unique_ptr<ParticleShifting> law(ShiftingLaw name, const PeriodicLattice& L) {
  ShiftingChoice c;
  c.law = name;
  c.h_over_dr = L.h / L.dr;
  return make_shifting(c);
}

class Laws : public ::testing::TestWithParam<ShiftingLaw> {};
}  // namespace

INSTANTIATE_TEST_SUITE_P(Shifting, Laws, ::testing::Values(ShiftingLaw::xu2009, ShiftingLaw::lind2012));

TEST_P(Laws, PerfectLatticeIsNotShifted) {
  PeriodicLattice L(30, 1.3);
  for (double& u : L.particles.u) u = 1.0;
  const auto x0 = L.particles.x, y0 = L.particles.y;
  auto shifting = law(GetParam(), L);
  shifting->shift(L.list, L.box, 1.0, 0.01, L.particles);
  for (std::size_t a = 0; a < L.size(); ++a) {
    EXPECT_NEAR(L.particles.x[a], x0[a], 1e-12);
    EXPECT_NEAR(L.particles.y[a], y0[a], 1e-12);
  }
}

TEST_P(Laws, MakesAPerturbedDistributionMoreUniform) {
  PeriodicLattice L(30, 1.3);
  auto& s = L.particles;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-0.2 * L.dr, 0.2 * L.dr);
  for (std::size_t a = 0; a < L.size(); ++a) {
    s.x[a] = L.box.wrap_x(s.x[a] + d(rng));
    s.y[a] = L.box.wrap_y(s.y[a] + d(rng));
    s.u[a] = 1.0;  // uniform flow: the Taylor correction must leave it unchanged
  }
  const double before = kernel_sum_spread(s, L.box, L.h);
  auto shifting = law(GetParam(), L);
  for (int pass = 0; pass < 20; ++pass) {
    ScaledKernel<QuinticSpline> k{L.h};
    CellList cells(L.box, k.radius());
    cells.bin(s.x, s.y);
    build_neighbour_list(cells, L.box, s.x, s.y, s.h, QuinticSpline::support, L.list);
    fill_kernel_gradients(k, s.h, L.list);
    shifting->shift(L.list, L.box, 1.0, 0.1 * L.h, s);
    for (std::size_t a = 0; a < L.size(); ++a) s.y[a] = L.box.wrap_y(s.y[a]);
  }
  const double after = kernel_sum_spread(s, L.box, L.h);
  EXPECT_LT(after, 0.5 * before) << before << " -> " << after;
  for (std::size_t a = 0; a < L.size(); ++a) EXPECT_NEAR(s.u[a], 1.0, 1e-12);
}

// Two particles closed to a fiftieth of a spacing along a lattice row (as on the exact
// stagnation line of an unperturbed start, where symmetry leaves them no way aside): the law's
// 1 / r^2 shift would be many spacings; the cap holds it to a fifth of one, and it parts them.
TEST_P(Laws, ShiftOfParticlesThatNearlyTouchIsCapped) {
  PeriodicLattice L(30, 1.3);
  auto& s = L.particles;
  for (double& u : s.u) u = 1.0;
  const std::size_t a = 15 * 30 + 15, b = a + 1;  // neighbours along x
  s.x[a] = s.x[b] - 0.02 * L.dr;
  ScaledKernel<QuinticSpline> k{L.h};
  CellList cells(L.box, k.radius());
  cells.bin(s.x, s.y);
  build_neighbour_list(cells, L.box, s.x, s.y, s.h, QuinticSpline::support, L.list);
  fill_kernel_gradients(k, s.h, L.list);
  const auto x0 = s.x, y0 = s.y;
  law(GetParam(), L)->shift(L.list, L.box, 1.0, 0.5 * L.h, s);
  double largest = 0;
  for (std::size_t c = 0; c < L.size(); ++c)
    largest = std::max(largest, std::hypot(L.box.wrap_dx(s.x[c] - x0[c]), s.y[c] - y0[c]));
  EXPECT_LE(largest, 0.2 * L.dr * (1 + 1e-12));
  EXPECT_GT(largest, 0.01 * L.dr);  // they are moved apart, not left
  EXPECT_GT(L.box.wrap_dx(s.x[b] - s.x[a]), 0.02 * L.dr);
}

TEST(Shifting, NoneLeavesParticlesAlone) {
  PeriodicLattice L(20, 1.3);
  L.particles.x[5] += 0.3 * L.dr;
  const auto x0 = L.particles.x;
  law(ShiftingLaw::none, L)->shift(L.list, L.box, 1.0, 0.01, L.particles);
  EXPECT_EQ(L.particles.x, x0);
}
