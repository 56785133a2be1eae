// The particle-to-grid sampler of the averaged fields: exact for linear fields (MLS), exact for
// constants (Shepard), second-order convergent for a quadratic field, and time averages that
// cover the requested window.
#include <gtest/gtest.h>

#include <cmath>

#include "diagnostics/field_sampler.hpp"
#include "input/parameters.hpp"
#include "support/lattice.hpp"

using namespace isph;
using isph::test::PeriodicLattice;

namespace {

// A lattice of n x n fluid particles moved pseudo-randomly by up to `jitter` dr, carrying the
// fields.
PeriodicLattice jittered(int n, double (*field)(double, double), double jitter = 0.2) {
  PeriodicLattice L(n, 1.3);
  ParticleStore& s = L.particles;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] += jitter * L.dr * std::sin(12.9898 * static_cast<double>(i) + 1.0);
    s.y[i] += jitter * L.dr * std::cos(78.233 * static_cast<double>(i) + 2.0);
    s.u[i] = field(s.x[i], s.y[i]);
    s.v[i] = 2 * field(s.x[i], s.y[i]);
    s.p[i] = -field(s.x[i], s.y[i]);
  }
  return L;
}

SamplingParams params(Interpolation interpolation, double window = 0) {
  SamplingParams p = default_parameters().sampling;
  p.interval = 1;
  p.average_window = window;
  p.interpolation = interpolation;
  return p;
}

// Largest error of the interpolated u, v, p over nodes in the middle of the unit square (away
// from the periodic seam, across which a non-periodic field jumps); with `rms` the root mean
// square instead (the disorder makes the largest error a noisy measure of the order).
double worst_error(const PeriodicLattice& L, Interpolation how, double (*field)(double, double),
                   bool rms = false) {
  FieldSampler sampler(params(how), L.box, make_sampling_grid(0.02, 0.3, 0.7, 0.3, 0.7),
                       KernelType::quintic);
  const AveragedFields f = sampler.interpolate(L.particles);
  const SamplingGrid& g = sampler.grid();
  double worst = 0, squares = 0;
  for (std::size_t k = 0; k < g.nodes(); ++k) {
    const double exact = field(g.x[k % g.x.size()], g.y[k / g.x.size()]);
    EXPECT_EQ(f.count[k], 1);
    worst = std::max({worst, std::fabs(f.u[k] - exact), std::fabs(f.v[k] - 2 * exact),
                      std::fabs(f.p[k] + exact)});
    squares += std::pow(f.u[k] - exact, 2);
  }
  return rms ? std::sqrt(squares / static_cast<double>(g.nodes())) : worst;
}

double linear(double x, double y) { return 1.0 + 2.0 * x - 3.0 * y; }
double constant(double, double) { return 0.7; }
double quadratic(double x, double y) { return x * x + 0.5 * x * y - y * y; }

}  // namespace

TEST(FieldSampler, GridHasNodesOnTheCentrelineAndTheBodyCentre) {
  const SamplingGrid g = make_sampling_grid(0.1, -2.05, 3.0, -2.5, 2.5);
  EXPECT_NEAR(g.x.front(), -2.0, 1e-12);
  EXPECT_NEAR(g.x.back(), 3.0, 1e-12);
  EXPECT_EQ(g.y.size(), 51u);
  EXPECT_EQ(g.y[25], 0.0);
  EXPECT_EQ(g.x[20], 0.0);
}

TEST(FieldSampler, MlsReproducesALinearFieldExactly) {
  const PeriodicLattice L = jittered(30, linear);
  EXPECT_LT(worst_error(L, Interpolation::mls, linear), 1e-10);
  // Shepard weights alone are not linear-exact on a disordered arrangement.
  EXPECT_GT(worst_error(L, Interpolation::shepard, linear), 1e-4);
}

TEST(FieldSampler, ShepardReproducesAConstantExactly) {
  EXPECT_LT(worst_error(jittered(30, constant), Interpolation::shepard, constant), 1e-12);
}

TEST(FieldSampler, MlsConvergesAtSecondOrderForAQuadraticField) {
  // On the lattice the order is clean; on a disordered arrangement the error constant depends
  // on the arrangement, so there the test bounds error / dr^2 at every resolution.
  const double coarse = worst_error(jittered(20, quadratic, 0), Interpolation::mls, quadratic, true);
  const double fine = worst_error(jittered(40, quadratic, 0), Interpolation::mls, quadratic, true);
  std::printf("MLS quadratic on the lattice: rms error %.3e (dr = 1/20), %.3e (dr = 1/40), order %.2f\n",
              coarse, fine, std::log2(coarse / fine));
  EXPECT_NEAR(std::log2(coarse / fine), 2.0, 0.2);
  for (int n : {20, 40, 80}) {
    const double dr = 1.0 / n;
    const double e = worst_error(jittered(n, quadratic), Interpolation::mls, quadratic, true);
    std::printf("MLS quadratic, 0.2 dr disorder, dr = 1/%d: rms error %.3e = %.3f dr^2\n", n, e, e / (dr * dr));
    EXPECT_LT(e / (dr * dr), 0.1);
  }
}

TEST(FieldSampler, AveragesOverTheWindowEndingAtTheLastSample) {
  PeriodicLattice L = jittered(20, constant);
  // window 10: blocks of 1 time unit; samples at t = 0..29 with value t.
  FieldSampler sampler(params(Interpolation::shepard, 10.0), L.box, make_sampling_grid(0.25, 0.25, 0.75, 0.25, 0.75),
                       KernelType::quintic);
  for (int t = 0; t < 30; ++t) {
    for (std::size_t i = 0; i < L.size(); ++i) L.particles.u[i] = t;
    ASSERT_TRUE(sampler.due(t));
    sampler.sample(L.particles, t);
    EXPECT_FALSE(sampler.due(t + 0.5));
  }
  const AveragedFields f = sampler.average();
  EXPECT_EQ(f.samples, 11);  // t = 19 .. 29: the blocks starting within 10 of the last sample
  EXPECT_NEAR(f.u[0], 24.0, 1e-9);
  EXPECT_EQ(f.t_first, 19.0);
  EXPECT_EQ(f.t_last, 29.0);
}
