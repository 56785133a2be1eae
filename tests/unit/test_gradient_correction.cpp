// Kernel gradient correction (sph/gradient_correction.hpp): the renormalised and zero-sum
// gradient and divergence are exact for linear fields on a disordered patch of particles,
// including at the patch's edges and corners where the support is truncated and the plain SPH
// sums are badly wrong; on a regular full support the correction is (almost) the identity; and
// the zero-sum form takes a particle's own value out of its gradient and divergence where the
// renormalised one keeps it (a fine particle among coarse ones off their lattice).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "pressure/ppe_solver.hpp"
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
      fill_kernel_gradients(k, particles.h, list, true);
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

TEST(GradientCorrection, ZeroSumLinearFieldsExactOnADisorderedPatchWithFreeEdges) {
  const Patch P(20, 0.2);
  Renormalisation L;
  compute_zero_sum_correction(P.list, P.particles.volume, L);
  ASSERT_TRUE(L.zero_sum());
  EXPECT_LT(worst_gradient_error(P, &L), 1e-9);
  EXPECT_LT(worst_divergence_error(P, &L), 1e-9);
}

// On a full regular support G = 0 by symmetry: gamma vanishes and the zero-sum operators are
// the renormalised ones.
TEST(GradientCorrection, ZeroSumIsTheRenormalisationOnAFullRegularSupport) {
  isph::test::PeriodicLattice lattice(20, 1.3);
  Kernel(KernelType::quintic).visit(lattice.h, [&](auto k) {
    fill_kernel_gradients(k, lattice.particles.h, lattice.list, true);
  });
  Renormalisation R, Z;
  compute_renormalisation(lattice.list, lattice.particles.volume, R);
  compute_zero_sum_correction(lattice.list, lattice.particles.volume, Z);
  const auto& s = lattice.particles;
  std::vector<double> u(lattice.size()), v(lattice.size()), div_r, div_z;
  for (std::size_t a = 0; a < lattice.size(); ++a) {
    u[a] = std::sin(2 * M_PI * s.x[a]) * std::cos(2 * M_PI * s.y[a]);
    v[a] = 0.5 * std::cos(2 * M_PI * s.x[a]);
    EXPECT_LT(std::hypot(Z.gamma_x[a], Z.gamma_y[a]) * lattice.h, 1e-10);
  }
  velocity_divergence(lattice.list, u, v, s.volume, div_r, &R);
  velocity_divergence(lattice.list, u, v, s.volume, div_z, &Z);
  for (std::size_t a = 0; a < lattice.size(); ++a) EXPECT_NEAR(div_z[a], div_r[a], 1e-9);
}

namespace {

// A coarse periodic lattice (dr = 1/20) with a fine cluster off that lattice: one particle of
// three levels finer (spacing dr/8, 1/64 of a coarse volume, h/8) with one of one level finer
// and one of two levels finer close to it, the mix of levels around a stray of a refinement
// zone far from its zone. The stray's support is lopsided: |G| is of order 1/h, where a regular
// lattice gives about zero.
struct StrayNeighbourhood {
  ParticleStore particles;
  DomainBox box = isph::test::unit_periodic_square();
  NeighbourList list;
  std::size_t stray = 0;
  StrayNeighbourhood() {
    const int n = 20;
    const double dr = 1.0 / n;
    auto add = [&](double x, double y, double spacing) {
      const std::size_t a = particles.size();
      particles.push_back(x, y, Kind::fluid, Wall::none, -1, 0, 0);
      particles.h[a] = 1.3 * spacing;
      particles.volume[a] = particles.mass[a] = spacing * spacing;
      return a;
    };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) add((i + 0.5) * dr, (j + 0.5) * dr, dr);
    const double x0 = 0.5 + 0.23 * dr, y0 = 0.5 + 0.31 * dr;
    stray = add(x0, y0, dr / 8);
    add(x0 - 0.31 * dr, y0 + 0.12 * dr, dr / 2);
    add(x0 + 0.18 * dr, y0 - 0.37 * dr, dr / 4);
    particles.refresh_owner_indices();
    Kernel(KernelType::quintic).visit(1.3 * dr, [&](auto k) {
      CellList cells(box, k.radius() / 8);
      cells.bin(particles.x, particles.y);
      build_neighbour_list(cells, box, particles.x, particles.y, particles.h, QuinticSpline::support, list);
      fill_kernel_gradients(k, particles.h, list, true);
    });
  }
  /// The stray's own share of its gradient and divergence: of the field that is 1 on it and 0
  /// on every other particle (p, then u and v in turn), |grad p| + |div u| + |div v| at the stray.
  double self_coupling(const Renormalisation& L) const {
    std::vector<double> one(particles.size(), 0.0), zero(particles.size(), 0.0), gx, gy, du, dv;
    one[stray] = 1;
    pressure_gradient(list, one, particles.volume, 1.0, gx, gy, GradientForm::difference, &L);
    velocity_divergence(list, one, zero, particles.volume, du, &L);
    velocity_divergence(list, zero, one, particles.volume, dv, &L);
    return std::hypot(gx[stray], gy[stray]) + std::fabs(du[stray]) + std::fabs(dv[stray]);
  }
  /// |G| h of the stray: its kernel-gradient sum in units of 1/h.
  double gradient_sum() const {
    double gx = 0, gy = 0;
    for (std::int64_t k = list.offset[stray]; k < list.offset[stray + 1]; ++k) {
      gx += particles.volume[list.index[k]] * list.F[k] * list.dx[k];
      gy += particles.volume[list.index[k]] * list.F[k] * list.dy[k];
    }
    return std::hypot(gx, gy) * particles.h[stray];
  }
};

}  // namespace

TEST(GradientCorrection, ZeroSumTakesAStraysOwnValueOutOfItsGradientAndDivergence) {
  const StrayNeighbourhood N;
  EXPECT_GT(N.gradient_sum(), 0.05);  // lopsided: a regular lattice gives < 1e-12
  Renormalisation R, Z;
  compute_renormalisation(N.list, N.particles.volume, R);
  compute_zero_sum_correction(N.list, N.particles.volume, Z);
  const double renormalised = N.self_coupling(R), zero_sum = N.self_coupling(Z);
  std::printf("stray's |G| h = %.3f; own share of gradient + divergence [1/length]: renormalised %.3g, zero_sum %.3g\n",
              N.gradient_sum(), renormalised, zero_sum);
  EXPECT_GT(renormalised * N.particles.h[N.stray], 0.05);
  EXPECT_LT(zero_sum, 1e-9 * renormalised);
  // And the zero-sum operators stay exact for linear fields there.
  std::vector<double> p(N.particles.size()), u(N.particles.size()), v(N.particles.size()), gx, gy, div;
  for (std::size_t a = 0; a < N.particles.size(); ++a) {
    const double x = N.particles.x[N.stray] + N.box.wrap_dx(N.particles.x[a] - N.particles.x[N.stray]);
    const double y = N.particles.y[N.stray] + N.box.wrap_dy(N.particles.y[a] - N.particles.y[N.stray]);
    p[a] = 3.0 * x - 2.0 * y;
    u[a] = 1.5 * x + 0.7 * y;
    v[a] = -0.4 * x + 2.5 * y;
  }
  pressure_gradient(N.list, p, N.particles.volume, 1.0, gx, gy, GradientForm::difference, &Z);
  velocity_divergence(N.list, u, v, N.particles.volume, div, &Z);
  EXPECT_NEAR(gx[N.stray], 3.0, 1e-9);
  EXPECT_NEAR(gy[N.stray], -2.0, 1e-9);
  EXPECT_NEAR(div[N.stray], 4.0, 1e-9);
}

// The instability the zero sum removes, measured on the projection itself: the stray of
// StrayNeighbourhood moves at 0.1 relative to a uniform flow, and the flow is projected again
// and again (Eq. 7 with the Laplacian of Eq. 13, renormalised, then Eq. 8 with the same
// corrected gradient as the divergence). Its volume is negligible to its neighbours, so its
// own row alone sets its pressure; with the renormalised gradient each projection multiplies
// its relative velocity along L G by up to 1 + |L G|^2 / (rho sum_b |A_ab|), whatever dt is. With the zero sum its own velocity does not enter its divergence, and its pressure
// does not enter its gradient: the projections leave it as it is, up to its neighbours' small
// response.
TEST(GradientCorrection, RepeatedProjectionsAmplifyAStraysRelativeVelocityUnlessTheSumIsZero) {
  const StrayNeighbourhood N;
  const auto& s = N.particles;
  Renormalisation laplacian;
  compute_renormalisation(N.list, s.volume, laplacian);
  auto growth = [&](const Renormalisation& L, int projections) {
    std::vector<double> u(s.size(), 1.0), v(s.size(), 0.0), div, gx, gy, offsets(s.size(), 0.0);
    u[N.stray] += 0.08;
    v[N.stray] += 0.06;
    PpeParams prm = default_parameters().ppe;
    prm.tolerance = 1e-12;
    prm.max_iterations = 500;
    PressureSolver solver(MPI_COMM_WORLD, prm);
    PressureOptions options;
    options.laplacian_correction = &laplacian;
    const double dt = 1e-3;
    for (int i = 0; i < projections; ++i) {
      velocity_divergence(N.list, u, v, s.volume, div, &L);
      PressureSystem sys;
      number_unknowns(s, s.size(), true, MPI_COMM_WORLD, sys);
      assemble_pressure_system(N.list, s, div, offsets, dt, 1.0, 0.01, s.id[0], sys, options);
      std::vector<double> q(sys.rows(), 0.0), p(s.size(), 0.0);
      EXPECT_TRUE(solver.solve(sys, q).converged);
      for (std::size_t r = 0; r < sys.rows(); ++r) p[sys.row_particle[r]] = q[r];
      pressure_gradient(N.list, p, s.volume, 1.0, gx, gy, GradientForm::difference, &L);
      for (std::size_t a = 0; a < s.size(); ++a) {
        u[a] -= dt * gx[a];
        v[a] -= dt * gy[a];
      }
    }
    // Relative to the volume-weighted mean of its neighbours.
    double su = 0, sv = 0, sw = 0;
    for (std::int64_t k = N.list.offset[N.stray]; k < N.list.offset[N.stray + 1]; ++k) {
      const auto b = N.list.index[k];
      su += s.volume[b] * u[b];
      sv += s.volume[b] * v[b];
      sw += s.volume[b];
    }
    return std::hypot(u[N.stray] - su / sw, v[N.stray] - sv / sw) / 0.1;
  };
  Renormalisation R, Z;
  compute_renormalisation(N.list, s.volume, R);
  compute_zero_sum_correction(N.list, s.volume, Z);
  // The predicted gain per projection, |L G|^2 / diag, from the stray's row.
  double gx = 0, gy = 0, diag = 0;
  for (std::int64_t k = N.list.offset[N.stray]; k < N.list.offset[N.stray + 1]; ++k) {
    const auto b = N.list.index[k];
    gx += s.volume[b] * N.list.F[k] * N.list.dx[k];
    gy += s.volume[b] * N.list.F[k] * N.list.dy[k];
    const double eta2 = pair_eta2(0.01, pair_smoothing_length(s.h[N.stray], s.h[b]));
    diag -= corrected_laplacian_weight(laplacian, N.stray, N.list.dx[k], N.list.dy[k], N.list.F[k],
                                       N.list.r2[k], eta2, s.volume[b], 1.0);
  }
  R.apply(N.stray, gx, gy);
  const double predicted = (gx * gx + gy * gy) / diag;
  const double renormalised = growth(R, 60) / growth(R, 40), zero_sum = growth(Z, 60);
  std::printf("stray: predicted gain per projection %.4f; measured over projections 41-60 %.4f; "
              "zero_sum: relative speed after 60 projections over its start %.3f\n",
              predicted, std::pow(renormalised, 1.0 / 20) - 1, zero_sum);
  // The prediction takes the neighbours' rows as deaf to the stray; its two close companions
  // (a 16th and a quarter of a coarse volume) answer a little and take away part of the gain.
  const double measured = std::pow(renormalised, 1.0 / 20) - 1;
  EXPECT_GT(predicted, 0.01);
  EXPECT_GT(measured, 0.5 * predicted);
  EXPECT_LT(measured, 1.1 * predicted);
  EXPECT_LT(zero_sum, 1.0);
}
