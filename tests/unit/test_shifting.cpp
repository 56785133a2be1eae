// Particle shifting (Xu, Stansby & Laurence 2009; the Fickian law of Lind et al. 2012): no
// shift on a perfect lattice, and on a perturbed lattice the shift makes the particle
// distribution more uniform (smaller spread of the kernel sum) and keeps a uniform velocity
// field unchanged; the Taylor term with the corrected gradient carries a linear velocity field
// to the shifted position exactly, across a zone face too.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sph/gradient_correction.hpp"
#include "sph/shifting.hpp"
#include "support/lattice.hpp"

using namespace isph;
using isph::test::GradedPeriodicLattice;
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

// A linear velocity field on a disordered graded set (a fine strip, two zone faces): after the
// shift, u_a must be the field at the particle's new position. With the corrected gradient
// (either correction) the Taylor term is exact; the plain gradient misses by the error of a
// disordered, one-sided sum, largest at the faces. Particles within a support of the periodic
// square's edges, where the linear field wraps, are not checked.
TEST_P(Laws, CorrectedTaylorTermCarriesALinearFieldExactlyAcrossZoneFaces) {
  auto field_u = [](double x, double y) { return 0.2 + 0.7 * x - 0.4 * y; };
  auto field_v = [](double x, double y) { return -0.1 + 0.3 * x - 0.7 * y; };
  // `taylor`: the correction of the Taylor term's gradient ('none': the plain gradient).
  auto largest_error = [&](Correction taylor, bool faces_only) {
    GradedPeriodicLattice G(40, 1.3, 0.4, 0.6, 0.15, 5);
    ParticleStore& s = G.particles;
    for (std::size_t a = 0; a < G.size(); ++a) {
      s.u[a] = field_u(s.x[a], s.y[a]);
      s.v[a] = field_v(s.x[a], s.y[a]);
    }
    const std::unique_ptr<GradientCorrection> correction = make_gradient_correction(taylor);
    correction->update(G.list, s.volume);
    const auto x0 = s.x, y0 = s.y;
    ShiftingChoice c;
    c.law = GetParam();
    c.h_over_dr = 1.3;
    make_shifting(c)->shift(G.list, G.box, 1.0, 0.5 * G.h, s, correction->matrices());
    double largest = 0, moved = 0;
    const double margin = 0.15;  // above the coarse support, 3 h = 0.0975
    for (std::size_t a = 0; a < G.size(); ++a) {
      if (x0[a] < margin || x0[a] > 1 - margin || y0[a] < margin || y0[a] > 1 - margin) continue;
      if (faces_only && std::min(std::fabs(x0[a] - 0.4), std::fabs(x0[a] - 0.6)) > 3 * G.h) continue;
      const double x = x0[a] + G.box.wrap_dx(s.x[a] - x0[a]), y = s.y[a];
      moved = std::max(moved, std::hypot(x - x0[a], y - y0[a]));
      largest = std::max({largest, std::fabs(s.u[a] - field_u(x, y)), std::fabs(s.v[a] - field_v(x, y))});
    }
    EXPECT_GT(moved, 0.02 * G.dr);  // the shifts are not nil, so the Taylor term is exercised
    return largest;
  };
  const double plain = largest_error(Correction::none, true);
  const double corrected = largest_error(Correction::renormalised, false);
  const double corrected_zero_sum = largest_error(Correction::zero_sum, false);
  std::printf("largest |u - u(x + dr)| after the shift: plain (faces) %.3e, renormalised %.3e, zero sum %.3e\n",
              plain, corrected, corrected_zero_sum);
  EXPECT_LT(corrected, 1e-12);
  EXPECT_LT(corrected_zero_sum, 1e-12);
  EXPECT_GT(plain, 1e-4);  // the plain sum is wrong by far more: the test tells the two apart
}
