// Kernels (Eq. 2): normalisation in the continuum and on a lattice, and the gradient identity
// sum_b V r_ab (x) grad_a W_ab = -I on an interior lattice point. Floating-point traps are on
// in every test (tests/test_main.cpp): a division by zero or NaN inside a kernel fails it; the
// first test here checks that they are.
#include <fenv.h>
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "sph/kernels.hpp"

using namespace isph;

TEST(FloatingPointTraps, AreOnInEveryThread) {
  const int wanted = FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW;
  int threads_without = 0;
#pragma omp parallel reduction(+ : threads_without)
  threads_without += (fegetexcept() & wanted) != wanted;
  EXPECT_EQ(threads_without, 0);
  EXPECT_EQ(fegetexcept() & wanted, wanted);
}

namespace {

template <class K>
double continuum_integral(double h) {
  // integral of W over the plane = integral_0^R W(r) 2 pi r dr (Simpson, 20000 intervals)
  ScaledKernel<K> k{h};
  const int n = 20000;
  const double R = k.radius(), step = R / n;
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = i * step, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    s += w * k.W(r) * 2 * M_PI * r;
  }
  return s * step / 3;
}

// F = (1/r) dW/dr against a central difference of W.
template <class K>
double max_gradient_mismatch(double h) {
  ScaledKernel<K> k{h};
  double worst = 0;
  for (double q = 0.05; q < K::support - 0.05; q += 0.01) {
    const double r = q * h, e = 1e-6 * h;
    const double numeric = (k.W(r + e) - k.W(r - e)) / (2 * e) / r;
    worst = std::max(worst, std::fabs(numeric - k.F(r)) / std::fabs(k.F(h)));
  }
  return worst;
}

template <class K>
void lattice_sums(double h_over_dr, double& sum_w, double moment[2][2]) {
  const double dr = 0.1, h = h_over_dr * dr, V = dr * dr;
  ScaledKernel<K> k{h};
  const int m = static_cast<int>(std::ceil(k.radius() / dr)) + 1;
  sum_w = 0;
  moment[0][0] = moment[0][1] = moment[1][0] = moment[1][1] = 0;
  for (int i = -m; i <= m; ++i) {
    for (int j = -m; j <= m; ++j) {
      const double rx = -i * dr, ry = -j * dr, r = std::hypot(rx, ry);  // r_ab = r_a - r_b
      sum_w += V * k.W(r);
      if (r == 0 || r >= k.radius()) continue;
      const double F = k.F(r);
      moment[0][0] += V * rx * rx * F;
      moment[0][1] += V * rx * ry * F;
      moment[1][0] += V * ry * rx * F;
      moment[1][1] += V * ry * ry * F;
    }
  }
}

template <class K>
void check_kernel(double h_over_dr, double lattice_tolerance, double wide_tolerance) {
  EXPECT_NEAR(continuum_integral<K>(0.13), 1.0, 1e-8);
  EXPECT_LT(max_gradient_mismatch<K>(0.13), 1e-6);
  ScaledKernel<K> k{0.13};
  EXPECT_EQ(k.W(k.radius()), 0.0);
  EXPECT_EQ(k.F(k.radius() * 1.01), 0.0);
  EXPECT_TRUE(std::isfinite(k.F(1e-12)));
  double sum_w, moment[2][2];
  lattice_sums<K>(h_over_dr, sum_w, moment);
  EXPECT_NEAR(sum_w, 1.0, lattice_tolerance);
  EXPECT_NEAR(moment[0][0], -1.0, lattice_tolerance);
  EXPECT_NEAR(moment[1][1], -1.0, lattice_tolerance);
  EXPECT_NEAR(moment[0][1], 0.0, 1e-12);
  EXPECT_NEAR(moment[1][0], 0.0, 1e-12);
  // With more neighbours (h = 2 dr) the lattice sums close in on the continuum identities.
  lattice_sums<K>(2.0, sum_w, moment);
  EXPECT_NEAR(sum_w, 1.0, wide_tolerance);
  EXPECT_NEAR(moment[0][0], -1.0, wide_tolerance);
}

}  // namespace

// Lattice tolerances from the measured lattice errors at h = 1.3 dr: quintic 6e-4 (moment),
// cubic 1.1e-2, Wendland C2 2.6e-2 (it needs a wider h); all tighten at h = 2 dr.
TEST(Kernels, QuinticSpline) { check_kernel<QuinticSpline>(1.3, 1e-3, 1e-4); }
TEST(Kernels, CubicSpline) { check_kernel<CubicSpline>(1.3, 1.5e-2, 1e-3); }
TEST(Kernels, WendlandC2) { check_kernel<WendlandC2>(1.3, 3e-2, 2e-3); }
