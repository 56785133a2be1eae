// The PPE source on displaced positions (sph/displaced_divergence.hpp, scheme.divergence_positions):
// with no shift it is Eq. 11 (plain and renormalised); with a shift s it is the divergence
// that Eq. 11 gives on the particles actually moved by s u, neighbour list rebuilt there; and
// the renormalised and zero-sum forms stay exact for a linear field on the displaced disorder.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/displaced_divergence.hpp"
#include "sph/operators.hpp"
#include "support/lattice.hpp"

using namespace isph;

namespace {

// A periodic lattice with every particle moved by up to 0.2 dr: the disorder of a wake.
isph::test::PeriodicLattice disordered_lattice(int n) {
  isph::test::PeriodicLattice lattice(n, 1.3);
  lattice.jitter(0.2, 11);
  return lattice;
}

// A smooth periodic velocity with divergence of order 1, so that moving the particles changes it.
void periodic_velocity(const ParticleStore& s, std::vector<double>& u, std::vector<double>& v) {
  u.resize(s.size());
  v.resize(s.size());
  for (std::size_t a = 0; a < s.size(); ++a) {
    const double x = 2 * M_PI * s.x[a], y = 2 * M_PI * s.y[a];
    u[a] = std::sin(x) * std::cos(y) + 0.5 * std::cos(y);
    v[a] = 0.3 * std::sin(y) + 0.4 * std::sin(x);
  }
}

std::vector<double> displaced(const isph::test::PeriodicLattice& P, const std::vector<double>& u,
                              const std::vector<double>& v, double shift, Correction correction) {
  std::vector<double> div;
  Kernel(KernelType::quintic).visit(P.h, [&](auto k) {
    displaced_velocity_divergence(k, P.list, u, v, u, v, shift, P.particles.volume, P.particles.h, correction, div);
  });
  return div;
}

double worst_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(a[i] - b[i]));
  return worst;
}

}  // namespace

TEST(DisplacedDivergence, NoShiftIsEquation11) {
  const auto P = disordered_lattice(24);
  std::vector<double> u, v, plain, corrected;
  periodic_velocity(P.particles, u, v);
  Renormalisation L;
  compute_renormalisation(P.list, P.particles.volume, L);
  velocity_divergence(P.list, u, v, P.particles.volume, plain);
  velocity_divergence(P.list, u, v, P.particles.volume, corrected, &L);
  EXPECT_LT(worst_difference(displaced(P, u, v, 0.0, Correction::none), plain), 1e-10);
  EXPECT_LT(worst_difference(displaced(P, u, v, 0.0, Correction::renormalised), corrected), 1e-10);
  Renormalisation Z;
  compute_zero_sum_correction(P.list, P.particles.volume, Z);
  std::vector<double> zero_sum;
  velocity_divergence(P.list, u, v, P.particles.volume, zero_sum, &Z);
  EXPECT_LT(worst_difference(displaced(P, u, v, 0.0, Correction::zero_sum), zero_sum), 1e-10);
  EXPECT_GT(worst_difference(zero_sum, corrected), 1e-6);  // the disorder's G makes them differ
}

TEST(DisplacedDivergence, IsEquation11OnTheMovedParticles) {
  auto P = disordered_lattice(24);
  std::vector<double> u, v;
  periodic_velocity(P.particles, u, v);
  const double shift = 0.3 * P.dr;  // a time: |u| <= 1.5, so particles move up to 0.45 dr
  const auto forward = displaced(P, u, v, shift, Correction::renormalised);
  const auto backward = displaced(P, u, v, -shift, Correction::renormalised);
  const auto forward_plain = displaced(P, u, v, shift, Correction::none);
  for (std::size_t a = 0; a < P.size(); ++a) {  // move them and rebuild the list there
    P.particles.x[a] = P.box.wrap_x(P.particles.x[a] + shift * u[a]);
    P.particles.y[a] = P.box.wrap_y(P.particles.y[a] + shift * v[a]);
  }
  P.rebuild_neighbours();
  Renormalisation L;
  compute_renormalisation(P.list, P.particles.volume, L);
  std::vector<double> moved, moved_plain;
  velocity_divergence(P.list, u, v, P.particles.volume, moved, &L);
  velocity_divergence(P.list, u, v, P.particles.volume, moved_plain);
  // Equal but for pairs that enter the support during the move, at its edge (quintic:
  // grad W ~ (3 - q)^4 there; they make 1-3e-4 of the change here).
  const double change = worst_difference(forward, backward);
  EXPECT_GT(change, 0.1);  // the move matters at this size ...
  EXPECT_LT(worst_difference(forward, moved), 1e-3 * change);  // ... and is the one applied
  EXPECT_LT(worst_difference(forward_plain, moved_plain), 1e-3 * change);
  EXPECT_GT(worst_difference(backward, moved), 0.5 * change);
}

TEST(DisplacedDivergence, CorrectedFormsExactForALinearFieldOnTheDisplacedDisorder) {
  // u = A r, moved to r' = (I + s A) r, is the linear field A (I + s A)^-1 r' there: its
  // renormalised divergence is tr(A (I + s A)^-1) up to the pairs entering the support. A
  // periodic box cannot hold a linear field: the lattice is the interior of a large box.
  isph::test::PeriodicLattice P(24, 1.3);
  P.box.x_min = P.box.y_min = -2;
  P.box.length_x = P.box.length_y = 5;
  P.jitter(0.2, 5);  // nothing reaches the box's edges: no wrap
  const double axx = 1.5, axy = 0.7, ayx = -0.4, ayy = 2.5, s = 0.02;
  std::vector<double> u(P.size()), v(P.size());
  for (std::size_t a = 0; a < P.size(); ++a) {
    u[a] = axx * P.particles.x[a] + axy * P.particles.y[a];
    v[a] = ayx * P.particles.x[a] + ayy * P.particles.y[a];
  }
  // (I + sA)^-1 = [[1 + s ayy, -s axy], [-s ayx, 1 + s axx]] / det.
  const double det = (1 + s * axx) * (1 + s * ayy) - s * s * axy * ayx;
  const double expected = (axx * (1 + s * ayy) - axy * s * ayx - ayx * s * axy + ayy * (1 + s * axx)) / det;
  for (Correction correction : {Correction::renormalised, Correction::zero_sum}) {
    const auto div = displaced(P, u, v, s, correction);
    double worst = 0;
    for (std::size_t a = 0; a < P.size(); ++a) worst = std::max(worst, std::fabs(div[a] - expected));
    EXPECT_LT(worst, 1e-6) << option_name(correction);
  }
  EXPECT_GT(std::fabs(expected - (axx + ayy)), 0.05);  // the shift changes the answer
}
