// The pressure Poisson solve (Eq. 7 with Eq. 13) on a manufactured doubly periodic problem:
// p = sin(2 pi x) sin(2 pi y) with source lap p; BiCGSTAB + BoomerAMG must reach the tolerance
// and the solution must converge to p at close to second order as dr halves.
#include <gtest/gtest.h>

#include <cmath>

#include "pressure/ppe_solver.hpp"
#include "support/lattice.hpp"

using namespace isph;
using isph::test::PeriodicLattice;

namespace {

double manufactured_error(int n, int* iterations) {
  const PeriodicLattice L(n, 1.3);
  const auto& s = L.particles;
  const double k = 2 * M_PI, dt = 1.0;
  // L p = div / dt, so a "divergence" equal to the analytic Laplacian manufactures p.
  std::vector<double> divergence(L.size()), offsets(L.size(), 0.0);
  const std::int64_t reference = s.id[0];
  for (std::size_t i = 0; i < L.size(); ++i)
    divergence[i] = -2 * k * k * std::sin(k * s.x[i]) * std::sin(k * s.y[i]);
  PressureSystem sys;
  number_unknowns(s, s.size(), true, MPI_COMM_WORLD, sys);
  assemble_pressure_system(L.list, s, divergence, offsets, dt, 1.0, 1e-10,
                           reference, sys);
  PpeParams prm = default_parameters().ppe;
  prm.tolerance = 1e-10;
  prm.max_iterations = 500;
  PressureSolver solver(MPI_COMM_WORLD, prm);
  std::vector<double> p(sys.rows(), 0.0);
  const SolveStats stats = solver.solve(sys, p);
  EXPECT_TRUE(stats.converged);
  *iterations = stats.iterations;
  // Compare up to the free constant (the reference particle is pinned to 0).
  double mean_difference = 0;
  for (std::size_t r = 0; r < sys.rows(); ++r) {
    const auto a = sys.row_particle[r];
    mean_difference += p[r] - std::sin(k * s.x[a]) * std::sin(k * s.y[a]);
  }
  mean_difference /= static_cast<double>(sys.rows());
  double worst = 0;
  for (std::size_t r = 0; r < sys.rows(); ++r) {
    const auto a = sys.row_particle[r];
    worst = std::max(worst, std::fabs(p[r] - mean_difference - std::sin(k * s.x[a]) * std::sin(k * s.y[a])));
  }
  return worst;
}

}  // namespace

TEST(PressureSolve, ManufacturedPeriodicProblemConverges) {
  int it_coarse = 0, it_fine = 0;
  const double coarse = manufactured_error(20, &it_coarse), fine = manufactured_error(40, &it_fine);
  EXPECT_LT(fine, 0.02);
  EXPECT_GT(std::log2(coarse / fine), 1.7) << coarse << " " << fine;
  EXPECT_LT(it_fine, 60);  // AMG-preconditioned: iterations stay low as the grid refines
}

// A hierarchy built for one particle arrangement preconditions the next one (particles moved by
// a fraction of dr and the store re-ordered, rows kept by particle id): no rebuild, and the same
// solution as a fresh solver gives, to the solver tolerance.
TEST(PressureSolve, ReusedHierarchySolvesAMovedArrangement) {
  PeriodicLattice L(40, 1.3);
  const double k = 2 * M_PI;
  auto source = [&](const ParticleStore& s) {
    std::vector<double> d(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) d[i] = -2 * k * k * std::sin(k * s.x[i]) * std::sin(k * s.y[i]);
    return d;
  };
  PpeParams prm = default_parameters().ppe;
  prm.tolerance = 1e-10;
  prm.amg_reuse_steps = 10;
  prm.amg_rebuild_factor = 100;  // only the step count may force a rebuild here
  PressureSolver reused(MPI_COMM_WORLD, prm);
  const std::vector<double> no_offsets(L.size(), 0.0);
  const double eta2_factor = 1e-10;
  PressureSystem sys;
  EXPECT_TRUE(reused.rebuild_due(L.size()));
  number_unknowns(L.particles, L.size(), true, MPI_COMM_WORLD, sys);
  assemble_pressure_system(L.list, L.particles, source(L.particles), no_offsets, 1.0, 1.0,
                           eta2_factor, 0, sys);
  std::vector<double> p(sys.rows(), 0.0);
  const SolveStats first = reused.solve(sys, p);
  ASSERT_TRUE(first.converged);
  EXPECT_TRUE(first.rebuilt);

  // Move every particle by up to 0.05 dr and reverse the store.
  ParticleStore& s = L.particles;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.x[i] += 0.05 * L.dr * std::sin(12.9898 * i);
    s.y[i] += 0.05 * L.dr * std::cos(78.233 * i);
  }
  std::vector<std::int32_t> reversed(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) reversed[i] = static_cast<std::int32_t>(s.size() - 1 - i);
  s.reorder(reversed);
  L.rebuild_neighbours();
  EXPECT_FALSE(reused.rebuild_due(L.size()));
  number_unknowns(s, s.size(), false, MPI_COMM_WORLD, sys);
  assemble_pressure_system(L.list, s, source(s), no_offsets, 1.0, 1.0, eta2_factor, 0, sys);
  EXPECT_EQ(sys.row_particle[0], static_cast<std::int32_t>(s.size() - 1));  // id 0 keeps row 0
  const SolveStats second = reused.solve(sys, p);
  ASSERT_TRUE(second.converged);
  EXPECT_FALSE(second.rebuilt);
  EXPECT_LT(second.first_solve_iterations, 3 * first.first_solve_iterations + 5);

  PressureSolver fresh(MPI_COMM_WORLD, prm);
  std::vector<double> q(sys.rows(), 0.0);
  ASSERT_TRUE(fresh.solve(sys, q).converged);
  double worst = 0, scale = 0;
  for (std::size_t r = 0; r < sys.rows(); ++r) {
    worst = std::max(worst, std::fabs(p[r] - q[r]));
    scale = std::max(scale, std::fabs(q[r]));
  }
  EXPECT_LT(worst, 1e-6 * scale);
}
