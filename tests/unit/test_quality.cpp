// Distribution-quality diagnostics (diagnostics/quality.hpp): on a perfect lattice the kernel
// sum is 1 to the kernel's lattice error, the closest spacing is dr and a uniform flow has no
// divergence; disorder widens the kernel-sum spread and closes the spacing.
#include <gtest/gtest.h>

#include <cmath>

#include "diagnostics/quality.hpp"
#include "sph/operators.hpp"
#include "support/lattice.hpp"

using namespace isph;
using isph::test::PeriodicLattice;

namespace {
QualityTotals measure(PeriodicLattice& L) {
  std::vector<double> div;
  velocity_divergence(L.list, L.particles.u, L.particles.v, L.particles.volume, div);
  return measure_quality(L.list, L.particles, div, [](double r, double h) { return ScaledKernel<QuinticSpline>{h}.W(r); }).all;
}
}  // namespace

TEST(Quality, PerfectLatticeHasUnitKernelSumSpacingDrAndNoDivergence) {
  PeriodicLattice L(30, 1.3);
  for (double& u : L.particles.u) u = 1.0;
  const QualityTotals q = measure(L);
  EXPECT_EQ(q.fluid, 900);
  EXPECT_NEAR(q.kernel_sum / q.fluid, 1.0, 1e-3);  // quintic lattice sum at h = 1.3 dr: 6e-4
  EXPECT_NEAR(q.kernel_sum_max - q.kernel_sum_min, 0.0, 1e-12);
  EXPECT_NEAR(std::sqrt(q.min_spacing2), L.dr, 1e-12);
  EXPECT_LT(q.divergence_max, 1e-9);
}

TEST(Quality, DisorderWidensTheSpreadAndClosesTheSpacing) {
  PeriodicLattice L(30, 1.3);
  L.jitter(0.2, 5);
  const QualityTotals q = measure(L);
  EXPECT_GT(q.kernel_sum_max - q.kernel_sum_min, 0.02);
  EXPECT_LT(std::sqrt(q.min_spacing2), 0.8 * L.dr);
}

// The closest pair is named by its rows: one particle moved to a tenth of a spacing from
// another (not its lattice neighbour in storage order) is found with it, whichever row holds it.
TEST(Quality, ClosestPairIsTheParticleMovedBesideAnother) {
  PeriodicLattice L(30, 1.3);
  L.jitter(0.05, 3);
  const std::size_t moved = 437, target = 95;
  L.particles.x[moved] = L.particles.x[target] + 0.1 * L.dr;
  L.particles.y[moved] = L.particles.y[target];
  L.rebuild_neighbours();
  const QualityTotals q = measure(L);
  EXPECT_NEAR(std::sqrt(q.min_spacing2), 0.1 * L.dr, 1e-12);
  const std::size_t a = static_cast<std::size_t>(q.closest_a), b = static_cast<std::size_t>(q.closest_b);
  EXPECT_TRUE((a == moved && b == target) || (a == target && b == moved)) << a << " " << b;
}
