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
  assemble_pressure_system(L.list, s, divergence, offsets, dt, L.dr * L.dr, 1.0, 1e-10 * L.h * L.h,
                           reference, sys);
  PpeParams prm{1e-10, 500, 0.25, 10, 6, 4};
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
