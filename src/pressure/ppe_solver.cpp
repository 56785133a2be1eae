#include "pressure/ppe_solver.hpp"

#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sph/operators.hpp"

namespace isph {

ParallelEnvironment::ParallelEnvironment(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  HYPRE_Init();
}

ParallelEnvironment::~ParallelEnvironment() {
  HYPRE_Finalize();
  MPI_Finalize();
}

void assemble_pressure_system(const NeighbourList& list, const ParticleStore& s,
                              const std::vector<double>& divergence,
                              const std::vector<double>& dummy_offset, double dt, double volume,
                              double density, double eta2, std::int64_t reference_id,
                              PressureSystem& sys) {
  const std::size_t n = s.size();
  sys.unknown_of.assign(n, -1);
  sys.row_particle.clear();
  sys.reference_row = -1;
  for (std::size_t a = 0; a < n; ++a) {
    if (s.kind[a] == Kind::dummy) continue;
    if (s.id[a] == reference_id) sys.reference_row = static_cast<std::int32_t>(sys.row_particle.size());
    sys.unknown_of[a] = static_cast<std::int32_t>(sys.row_particle.size());
    sys.row_particle.push_back(static_cast<std::int32_t>(a));
  }
  if (sys.reference_row < 0) throw std::logic_error("pressure reference particle not found");
  const std::size_t rows = sys.rows();
  // Room for the diagonal plus one entry per neighbour; rows are compacted afterwards.
  std::vector<std::int64_t> capacity(rows + 1, 0);
  for (std::size_t r = 0; r < rows; ++r) {
    const auto a = sys.row_particle[r];
    capacity[r + 1] = capacity[r] + (list.offset[a + 1] - list.offset[a]) + 1;
  }
  std::vector<std::int32_t> column(capacity[rows]);
  std::vector<double> value(capacity[rows]);
  sys.row_size.resize(rows);
  sys.rhs.resize(rows);
#pragma omp parallel
  {
    std::vector<std::pair<std::int32_t, double>> entries;
#pragma omp for schedule(static)
    for (std::size_t r = 0; r < rows; ++r) {
      const std::int32_t a = sys.row_particle[r];
      entries.clear();
      double diagonal = 0, offset_source = 0;
      for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
        const std::int32_t b = list.index[k];
        const double w = -laplacian_weight(list.F[k], list.r2[k], eta2, volume, density);
        const bool dummy = s.kind[b] == Kind::dummy;
        if (dummy) offset_source += w * dummy_offset[b];
        const std::int32_t b_unknown = dummy ? sys.unknown_of[s.owner[b]] : sys.unknown_of[b];
        if (b_unknown == static_cast<std::int32_t>(r)) continue;  // p_a - p_a: no coupling
        diagonal += w;
        entries.emplace_back(b_unknown, -w);
      }
      sys.rhs[r] = -divergence[a] / dt + offset_source;
      std::sort(entries.begin(), entries.end());
      if (static_cast<std::int32_t>(r) == sys.reference_row) {
        // Keep the real equation for the compatibility correction, then pin p_ref = 0
        // (diagonal kept so the row is scaled like its neighbours for the AMG hierarchy).
        sys.reference_equation = entries;
        sys.reference_equation.emplace_back(static_cast<std::int32_t>(r), diagonal);
        sys.reference_rhs = sys.rhs[r];
        sys.rhs[r] = 0;
        entries.clear();
      }
      std::int64_t out = capacity[r];
      column[out] = static_cast<std::int32_t>(r);
      value[out++] = diagonal;
      for (std::size_t e = 0; e < entries.size(); ++e) {
        if (out > capacity[r] + 1 && column[out - 1] == entries[e].first) {
          value[out - 1] += entries[e].second;  // two dummies sharing an owner
        } else {
          column[out] = entries[e].first;
          value[out++] = entries[e].second;
        }
      }
      sys.row_size[r] = static_cast<std::int32_t>(out - capacity[r]);
    }
  }
  sys.row_offset.resize(rows + 1);
  sys.row_offset[0] = 0;
  for (std::size_t r = 0; r < rows; ++r) sys.row_offset[r + 1] = sys.row_offset[r] + sys.row_size[r];
  sys.column.resize(sys.row_offset[rows]);
  sys.value.resize(sys.row_offset[rows]);
#pragma omp parallel for schedule(static)
  for (std::size_t r = 0; r < rows; ++r) {
    std::copy_n(column.begin() + capacity[r], sys.row_size[r], sys.column.begin() + sys.row_offset[r]);
    std::copy_n(value.begin() + capacity[r], sys.row_size[r], sys.value.begin() + sys.row_offset[r]);
  }
}

PressureSolver::PressureSolver(MPI_Comm comm, const PpeParams& params)
    : comm_(comm), params_(params) {}

PressureSolver::~PressureSolver() = default;

SolveStats PressureSolver::solve(const PressureSystem& sys, std::vector<double>& pressure) {
  SolveStats stats;
  const HYPRE_BigInt rows = static_cast<HYPRE_BigInt>(sys.rows());
  if (pressure.size() != sys.rows()) throw std::logic_error("pressure vector of the wrong size");
  const HYPRE_BigInt lower = 0, upper = rows - 1;  // one rank owns every row for now
  double t0 = omp_get_wtime();

  HYPRE_IJMatrix A;
  HYPRE_IJMatrixCreate(comm_, lower, upper, lower, upper, &A);
  HYPRE_IJMatrixSetObjectType(A, HYPRE_PARCSR);
  std::vector<HYPRE_Int> sizes(sys.row_size.begin(), sys.row_size.end());
  HYPRE_IJMatrixSetRowSizes(A, sizes.data());
  HYPRE_IJMatrixInitialize(A);
  std::vector<HYPRE_BigInt> row_ids(rows), columns(sys.column.begin(), sys.column.end());
  for (HYPRE_BigInt r = 0; r < rows; ++r) row_ids[r] = lower + r;
  HYPRE_IJMatrixSetValues(A, static_cast<HYPRE_Int>(rows), sizes.data(), row_ids.data(),
                          columns.data(), sys.value.data());
  HYPRE_IJMatrixAssemble(A);
  HYPRE_ParCSRMatrix parcsr_A;
  HYPRE_IJMatrixGetObject(A, reinterpret_cast<void**>(&parcsr_A));

  HYPRE_IJVector b, x;
  HYPRE_IJVectorCreate(comm_, lower, upper, &b);
  HYPRE_IJVectorSetObjectType(b, HYPRE_PARCSR);
  HYPRE_IJVectorInitialize(b);
  HYPRE_IJVectorSetValues(b, static_cast<HYPRE_Int>(rows), row_ids.data(), sys.rhs.data());
  HYPRE_IJVectorAssemble(b);
  HYPRE_IJVectorCreate(comm_, lower, upper, &x);
  HYPRE_IJVectorSetObjectType(x, HYPRE_PARCSR);
  HYPRE_IJVectorInitialize(x);
  HYPRE_IJVectorSetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), pressure.data());
  HYPRE_IJVectorAssemble(x);
  HYPRE_ParVector par_b, par_x;
  HYPRE_IJVectorGetObject(b, reinterpret_cast<void**>(&par_b));
  HYPRE_IJVectorGetObject(x, reinterpret_cast<void**>(&par_x));
  double t1 = omp_get_wtime();
  stats.transfer_seconds = t1 - t0;

  HYPRE_Solver amg, krylov;
  HYPRE_BoomerAMGCreate(&amg);
  HYPRE_BoomerAMGSetCoarsenType(amg, params_.amg_coarsen_type);
  HYPRE_BoomerAMGSetInterpType(amg, params_.amg_interp_type);
  HYPRE_BoomerAMGSetPMaxElmts(amg, params_.amg_pmax);
  HYPRE_BoomerAMGSetStrongThreshold(amg, params_.amg_strong_threshold);
  HYPRE_BoomerAMGSetMaxIter(amg, 1);  // one V-cycle per preconditioner application
  HYPRE_BoomerAMGSetTol(amg, 0.0);
  HYPRE_BoomerAMGSetPrintLevel(amg, 0);

  HYPRE_ParCSRBiCGSTABCreate(comm_, &krylov);
  HYPRE_ParCSRBiCGSTABSetTol(krylov, params_.tolerance);
  HYPRE_ParCSRBiCGSTABSetMaxIter(krylov, params_.max_iterations);
  HYPRE_ParCSRBiCGSTABSetLogging(krylov, 1);
  HYPRE_ParCSRBiCGSTABSetPrecond(krylov, HYPRE_BoomerAMGSolve, HYPRE_BoomerAMGSetup, amg);
  HYPRE_ParCSRBiCGSTABSetup(krylov, parcsr_A, par_b, par_x);  // builds the AMG hierarchy
  double t2 = omp_get_wtime();
  stats.setup_seconds = t2 - t1;
  auto run_solve = [&] {
    HYPRE_ParCSRBiCGSTABSolve(krylov, parcsr_A, par_b, par_x);
    HYPRE_Int iterations = 0;
    HYPRE_ParCSRBiCGSTABGetNumIterations(krylov, &iterations);
    HYPRE_Real residual = 0;
    HYPRE_ParCSRBiCGSTABGetFinalRelativeResidualNorm(krylov, &residual);
    HYPRE_ClearAllErrors();
    stats.iterations += iterations;
    stats.relative_residual = std::max(stats.relative_residual, static_cast<double>(residual));
  };
  run_solve();
  HYPRE_IJVectorGetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), pressure.data());

  // Compatibility. The rows sum to zero, but the matrix is not symmetric, so the source is
  // compatible only up to an unknown left null vector; pinning p_ref alone would leave that
  // mismatch as a point source at the reference particle, whose pressure spreads along the
  // channel in proportion to its length. Solve once more with a uniform unit source (same
  // hierarchy), and add the multiple alpha of it that satisfies the reference row's own
  // equation: then every row holds with the mismatch spread as a uniform source alpha.
  // Cold start (zero guess): a warm start would carry solver state between steps that the
  // restart file does not hold, and a restarted run must match an uninterrupted one.
  uniform_response_.assign(rows, 0.0);
  std::vector<double> ones(rows, 1.0);
  ones[sys.reference_row] = 0.0;
  HYPRE_IJVectorSetValues(b, static_cast<HYPRE_Int>(rows), row_ids.data(), ones.data());
  HYPRE_IJVectorSetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), uniform_response_.data());
  run_solve();
  HYPRE_IJVectorGetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), uniform_response_.data());
  double row_of_p = 0, row_of_response = 0;
  for (const auto& [column, coefficient] : sys.reference_equation) {
    row_of_p += coefficient * pressure[column];
    row_of_response += coefficient * uniform_response_[column];
  }
  const double alpha = (sys.reference_rhs - row_of_p) / (row_of_response - 1.0);
  for (std::size_t r = 0; r < pressure.size(); ++r) pressure[r] += alpha * uniform_response_[r];
  stats.uniform_source = alpha;
  double t3 = omp_get_wtime();
  stats.solve_seconds = t3 - t2;
  stats.converged = std::isfinite(stats.relative_residual) && stats.relative_residual <= params_.tolerance &&
                    std::isfinite(alpha);
  HYPRE_ParCSRBiCGSTABDestroy(krylov);
  HYPRE_BoomerAMGDestroy(amg);
  HYPRE_IJVectorDestroy(b);
  HYPRE_IJVectorDestroy(x);
  HYPRE_IJMatrixDestroy(A);
  stats.transfer_seconds += omp_get_wtime() - t3;
  return stats;
}

}  // namespace isph
