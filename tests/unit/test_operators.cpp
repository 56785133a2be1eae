// SPH operators of section 2.2 on a doubly periodic lattice against analytic fields, with the
// observed order of convergence as dr halves (h = 1.3 dr): SPH smoothing error is O(h^2), so
// each operator must converge at close to second order.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "sph/operators.hpp"
#include "support/lattice.hpp"

using namespace isph;
using isph::test::PeriodicLattice;

namespace {

constexpr double k2pi = 2 * M_PI;

// Max error of an operator over the lattice of n x n particles.
using ErrorOf = std::function<double(const PeriodicLattice&)>;

double observed_order(const ErrorOf& error, double* fine_error = nullptr, int n = 20,
                      double h_over_dr = 1.3) {
  const PeriodicLattice coarse(n, h_over_dr), fine(2 * n, h_over_dr);
  const double e_coarse = error(coarse), e_fine = error(fine);
  if (fine_error) *fine_error = e_fine;
  return std::log2(e_coarse / e_fine);
}

double max_abs_difference(const std::vector<double>& a, const std::function<double(std::size_t)>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(a[i] - b(i)));
  return worst;
}

}  // namespace

TEST(Operators, DivergenceConvergesAtSecondOrder) {
  double e_fine = 0;
  const double order = observed_order(
      [](const PeriodicLattice& L) {
        const auto& s = L.particles;
        std::vector<double> u(L.size()), v(L.size()), div;
        for (std::size_t i = 0; i < L.size(); ++i) {
          u[i] = std::sin(k2pi * s.x[i]);
          v[i] = std::sin(k2pi * s.y[i]);
        }
        velocity_divergence(L.list, u, v, L.particles.volume, div);
        return max_abs_difference(div, [&](std::size_t i) {
          return k2pi * (std::cos(k2pi * s.x[i]) + std::cos(k2pi * s.y[i]));
        }) / (2 * k2pi);
      },
      &e_fine);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(e_fine, 0.02);
}

class PressureGradient : public ::testing::TestWithParam<GradientForm> {};

TEST_P(PressureGradient, ConvergesAtSecondOrder) {
  double e_fine = 0;
  const GradientForm form = GetParam();
  const double order = observed_order(
      [form](const PeriodicLattice& L) {
        const auto& s = L.particles;
        std::vector<double> p(L.size()), gx, gy;
        for (std::size_t i = 0; i < L.size(); ++i)
          p[i] = std::sin(k2pi * s.x[i]) * std::sin(k2pi * s.y[i]);
        for (double& value : p) value += 10.0;  // a free level: no effect on either form here
        pressure_gradient(L.list, p, L.particles.volume, 1.0, gx, gy, form);
        return std::max(max_abs_difference(gx, [&](std::size_t i) {
                          return k2pi * std::cos(k2pi * s.x[i]) * std::sin(k2pi * s.y[i]);
                        }),
                        max_abs_difference(gy, [&](std::size_t i) {
                          return k2pi * std::sin(k2pi * s.x[i]) * std::cos(k2pi * s.y[i]);
                        })) / k2pi;
      },
      &e_fine);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(e_fine, 0.02);
}

INSTANTIATE_TEST_SUITE_P(Forms, PressureGradient,
                         ::testing::Values(GradientForm::symmetric, GradientForm::difference));

namespace {
double laplacian_error(const PeriodicLattice& L, double eta2_factor) {
  const auto& s = L.particles;
  std::vector<double> p(L.size()), lap;
  for (std::size_t i = 0; i < L.size(); ++i) p[i] = std::sin(k2pi * s.x[i]) * std::sin(k2pi * s.y[i]);
  scalar_laplacian(L.list, p, L.particles.volume, L.particles.h, 1.0, eta2_factor, lap);
  return max_abs_difference(lap, [&](std::size_t i) { return -2 * k2pi * k2pi * p[i]; }) /
         (2 * k2pi * k2pi);
}
}  // namespace

// Eq. 13 with eta -> 0 converges at second order; eta^2 = 0.01 h^2 (the paper) leaves a bias
// of about eta^2 / <r^2>, measured 0.8 % at h = 1.3 dr, that does not shrink with dr.
TEST(Operators, PpeLaplacianConvergesAtSecondOrder) {
  double e_fine = 0;
  const double order =
      observed_order([](const PeriodicLattice& L) { return laplacian_error(L, 1e-10); }, &e_fine);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(e_fine, 0.02);
  const double biased = laplacian_error(PeriodicLattice(160, 1.3), 0.01);
  std::printf("Eq. 13 with eta^2 = 0.01 h^2, h = 1.3 dr, n = 160: relative error %.4f\n", biased);
  EXPECT_LT(biased, 0.012);
}

namespace {
// nu lap u for the divergence-free field u = (sin kx cos ky, -cos kx sin ky): -2 k^2 nu u.
double viscous_error(const PeriodicLattice& L, ViscousForm form, double eta2_factor = 0.01,
                     bool corrected = false) {
  const auto& s = L.particles;
  const double nu = 0.05;
  auto term = make_viscous_term(form, nu, eta2_factor, corrected);
  std::vector<double> u(L.size()), v(L.size()), ax, ay;
  for (std::size_t i = 0; i < L.size(); ++i) {
    u[i] = std::sin(k2pi * s.x[i]) * std::cos(k2pi * s.y[i]);
    v[i] = -std::cos(k2pi * s.x[i]) * std::sin(k2pi * s.y[i]);
  }
  term->accelerations(L.list, s, u, v, ax, ay);
  const double scale = 2 * k2pi * k2pi * nu;
  return std::max(max_abs_difference(ax, [&](std::size_t i) { return -scale * u[i]; }),
                  max_abs_difference(ay, [&](std::size_t i) { return -scale * v[i]; })) / scale;
}
}  // namespace

// Monaghan's form rests on fourth moments of the kernel over the neighbours, which a square
// lattice at h = 1.3 dr does not make isotropic: its error does not shrink with dr (printed:
// 4.4 % at n = 40, 4.9 % at n = 80). With h = 2 dr the lattice error is small and the smoothing error converges.
TEST(Operators, MonaghanViscousTermConverges) {
  double e_fine = 0;
  const double order = observed_order(
      [](const PeriodicLattice& L) { return viscous_error(L, ViscousForm::monaghan); }, &e_fine, 40, 2.0);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(e_fine, 0.005);
  const double e40 = viscous_error(PeriodicLattice(40, 1.3), ViscousForm::monaghan);
  const double e80 = viscous_error(PeriodicLattice(80, 1.3), ViscousForm::monaghan);
  std::printf("Monaghan viscous term at h = 1.3 dr: relative error %.4f (n = 40), %.4f (n = 80)\n",
              e40, e80);
  EXPECT_LT(e80, 0.06);
}

// Morris' form is the Laplacian of Eq. 13 applied to each velocity component.
TEST(Operators, MorrisViscousTermConverges) {
  double e_fine = 0;
  const double order = observed_order(
      [](const PeriodicLattice& L) { return viscous_error(L, ViscousForm::morris, 1e-10); }, &e_fine);
  EXPECT_GT(order, 1.8);
  EXPECT_LT(e_fine, 0.02);
}

// The particles of a run are not on a lattice: shifting keeps them near one, a few tenths of
// dr off. With a fixed relative disorder the plain sum is inconsistent (its weights no longer
// give the Laplacian's moments: the error grows as dr falls), while the sum corrected for
// linear and quadratic fields (scheme.viscous_correction = 'always', the graded runs' form)
// stays bounded, at the anisotropy of the disordered second moments that its scalar
// normalisation leaves. Printed, jitter 0.2 dr, n = 20 / 40 / 80: Morris plain 0.42 / 0.66 /
// 1.51, corrected 0.062 / 0.079 / 0.096; Monaghan plain 1.20 / 3.14 / 7.30, corrected 0.18 /
// 0.23 / 0.28.
TEST(Operators, CorrectedViscousTermStaysConsistentOnADisorderedLattice) {
  for (ViscousForm form : {ViscousForm::morris, ViscousForm::monaghan}) {
    double plain[3], corrected[3];
    for (int level = 0; level < 3; ++level) {
      PeriodicLattice L(20 << level, 1.3);
      L.jitter(0.2, 7);
      plain[level] = viscous_error(L, form, 0.01, false);
      corrected[level] = viscous_error(L, form, 0.01, true);
    }
    std::printf("%s viscous term, lattice jittered by 0.2 dr, n = 20 / 40 / 80: relative error plain %.4f / %.4f / %.4f, "
                "corrected %.4f / %.4f / %.4f\n",
                option_name(form).c_str(), plain[0], plain[1], plain[2], corrected[0], corrected[1], corrected[2]);
    EXPECT_GT(plain[2], 2.5 * plain[0]) << option_name(form);  // inconsistent: grows as 1/dr
    EXPECT_LT(corrected[2], 1.7 * corrected[0]) << option_name(form);
    EXPECT_LT(corrected[2], 0.1 * plain[2]) << option_name(form);
    EXPECT_LT(corrected[2], form == ViscousForm::morris ? 0.12 : 0.35) << option_name(form);
  }
}

TEST(Operators, PairForcesAreAntisymmetric) {
  // The viscous pair term must change sign when a and b swap, so the forces on the body are
  // minus those on the fluid.
  for (ViscousForm form : {ViscousForm::monaghan, ViscousForm::morris}) {
    auto term = make_viscous_term(form, 0.1, 0.01);
    double ax = 0, ay = 0, bx = 0, by = 0;
    term->pair(0.3, -0.2, 0.05, 0.02, 0.05 * 0.05 + 0.02 * 0.02, -3.0, 0.01, 0.1, ax, ay);
    term->pair(-0.3, 0.2, -0.05, -0.02, 0.05 * 0.05 + 0.02 * 0.02, -3.0, 0.01, 0.1, bx, by);
    EXPECT_DOUBLE_EQ(ax, -bx) << option_name(form);
    EXPECT_DOUBLE_EQ(ay, -by) << option_name(form);
  }
}
