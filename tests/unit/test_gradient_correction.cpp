// Kernel gradient correction (sph/gradient_correction.hpp): the renormalised gradient and
// divergence are exact for linear fields on a disordered patch of particles, including at the
// patch's edges and corners where the support is truncated and the plain SPH sums are badly
// wrong; on a regular full support the correction is (almost) the identity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "sph/operators.hpp"
#include "support/lattice.hpp"

using namespace isph;

namespace {

// An n x n patch of particles, spacing dr, each moved by up to `disorder` dr, inside a periodic
// box much larger than the patch (so nothing wraps): the patch edge is a free surface.
struct Patch {
  ParticleStore particles;
  DomainBox box;
  NeighbourList list;
  double dr, h;
  Patch(int n, double disorder) {
    dr = 1.0 / n;
    h = 1.3 * dr;
    box.x_min = box.y_min = -1;
    box.length_x = box.length_y = 4;
    box.periodic_y = true;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> shift(-disorder * dr, disorder * dr);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        particles.push_back((i + 0.5) * dr + shift(rng), (j + 0.5) * dr + shift(rng), Kind::fluid,
                            Wall::none, -1, 0, 0);
    std::fill(particles.h.begin(), particles.h.end(), h);
    std::fill(particles.volume.begin(), particles.volume.end(), dr * dr);
    particles.refresh_owner_indices();
    Kernel(KernelType::quintic).visit(h, [&](auto k) {
      CellList cells(box, k.radius());
      cells.bin(particles.x, particles.y);
      build_neighbour_list(cells, box, particles.x, particles.y, particles.h, QuinticSpline::support, list);
      fill_kernel_gradients(k, particles.h, list);
    });
  }
  std::size_t size() const { return particles.size(); }
};

double worst_gradient_error(const Patch& P, const Renormalisation* L) {
  const auto& s = P.particles;
  std::vector<double> p(P.size()), gx, gy;
  for (std::size_t i = 0; i < P.size(); ++i) p[i] = 3.0 * s.x[i] - 2.0 * s.y[i] + 5.0;
  pressure_gradient(P.list, p, P.particles.volume, 1.0, gx, gy, GradientForm::difference, L);
  double worst = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    worst = std::max({worst, std::fabs(gx[i] - 3.0), std::fabs(gy[i] + 2.0)});
  return worst;
}

double worst_divergence_error(const Patch& P, const Renormalisation* L) {
  const auto& s = P.particles;
  std::vector<double> u(P.size()), v(P.size()), div;
  for (std::size_t i = 0; i < P.size(); ++i) {
    u[i] = 1.5 * s.x[i] + 0.7 * s.y[i];
    v[i] = -0.4 * s.x[i] + 2.5 * s.y[i];
  }
  velocity_divergence(P.list, u, v, P.particles.volume, div, L);
  double worst = 0;
  for (std::size_t i = 0; i < P.size(); ++i) worst = std::max(worst, std::fabs(div[i] - 4.0));
  return worst;
}

}  // namespace

TEST(GradientCorrection, LinearFieldsExactOnADisorderedPatchWithFreeEdges) {
  const Patch P(20, 0.2);
  Renormalisation L;
  compute_renormalisation(P.list, P.particles.volume, L);
  EXPECT_LT(worst_gradient_error(P, &L), 1e-9);
  EXPECT_LT(worst_divergence_error(P, &L), 1e-9);
  // Uncorrected, the truncated support at the edges loses a large part of the gradient.
  EXPECT_GT(worst_gradient_error(P, nullptr), 0.5);
  EXPECT_GT(worst_divergence_error(P, nullptr), 0.5);
}

TEST(GradientCorrection, NearIdentityOnAFullRegularSupport) {
  const isph::test::PeriodicLattice lattice(20, 1.3);
  Renormalisation L;
  compute_renormalisation(lattice.list, lattice.particles.volume, L);
  for (std::size_t a = 0; a < lattice.size(); ++a) {
    EXPECT_NEAR(L.xx[a], 1.0, 2e-3);
    EXPECT_NEAR(L.yy[a], 1.0, 2e-3);
    EXPECT_NEAR(L.xy[a], 0.0, 1e-12);
  }
}

// The renormalised Laplacian weight keeps Eq. 13's second-order convergence on the periodic
// lattice (eta -> 0), so the PPE option does not trade accuracy in the bulk.
TEST(GradientCorrection, RenormalisedLaplacianConvergesAtSecondOrder) {
  auto error = [](int n) {
    const isph::test::PeriodicLattice lattice(n, 1.3);
    const auto& s = lattice.particles;
    Renormalisation L;
    compute_renormalisation(lattice.list, lattice.particles.volume, L);
    const double k = 2 * M_PI;
    std::vector<double> p(lattice.size()), lap;
    for (std::size_t i = 0; i < lattice.size(); ++i) p[i] = std::sin(k * s.x[i]) * std::sin(k * s.y[i]);
    scalar_laplacian(lattice.list, p, lattice.particles.volume, lattice.particles.h, 1.0, 1e-10, lap, &L);
    double worst = 0;
    for (std::size_t i = 0; i < lattice.size(); ++i) worst = std::max(worst, std::fabs(lap[i] + 2 * k * k * p[i]));
    return worst / (2 * k * k);
  };
  const double coarse = error(20), fine = error(40);
  EXPECT_GT(std::log2(coarse / fine), 1.8);
  EXPECT_LT(fine, 0.02);
}
