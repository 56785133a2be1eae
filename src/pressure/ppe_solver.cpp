#include "pressure/ppe_solver.hpp"

#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "sph/operators.hpp"

namespace isph {

namespace {
// hypre reports an error through the return code of the call (its global error flag). Every
// call is checked: an error becomes a std::runtime_error naming the call and hypre's own
// description (the run then ends with exit status 1 and no further output).
void check_hypre(HYPRE_Int code, const char* call) {
  if (code == 0) return;
  char description[512] = {};
  HYPRE_DescribeError(code, description);
  throw std::runtime_error(std::string("hypre: ") + call + " returned error " + std::to_string(code) +
                           " (" + description + ")");
}
}  // namespace
#define ISPH_HYPRE(call) check_hypre(call, #call)

ParallelEnvironment::ParallelEnvironment(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  ISPH_HYPRE(HYPRE_Init());
}

ParallelEnvironment::~ParallelEnvironment() {
  HYPRE_Finalize();  // in a destructor: nothing to report to
  MPI_Finalize();
}

void number_unknowns(const ParticleStore& s, std::size_t owned, bool renumber, MPI_Comm comm,
                     PressureSystem& sys, bool wall_unknowns) {
  if (renumber || sys.row_of_id.empty()) {
    std::int64_t largest = 0;
    for (std::size_t a = 0; a < owned; ++a) largest = std::max(largest, s.id[a]);
    sys.row_of_id.assign(largest + 1, -1);
    std::int32_t rows = 0;
    for (std::size_t a = 0; a < owned; ++a)
      if (wall_unknowns || s.kind[a] != Kind::dummy) sys.row_of_id[s.id[a]] = rows++;
    sys.row_particle.resize(rows);
    std::int64_t below = 0, mine = rows;
    MPI_Exscan(&mine, &below, 1, MPI_INT64_T, MPI_SUM, comm);
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    if (rank == 0) below = 0;  // MPI_Exscan leaves rank 0's result undefined
    MPI_Allreduce(&mine, &sys.global_rows, 1, MPI_INT64_T, MPI_SUM, comm);
    if (sys.global_rows > std::numeric_limits<std::int32_t>::max())
      throw std::runtime_error("more PPE unknowns than this hypre build's 32-bit indices hold");
    sys.first_row = static_cast<std::int32_t>(below);
  }
  sys.column_of.assign(owned, -1);
  std::size_t found = 0;
  for (std::size_t a = 0; a < owned; ++a) {
    const std::int32_t row = s.id[a] < static_cast<std::int64_t>(sys.row_of_id.size())
                                 ? sys.row_of_id[s.id[a]] : -1;
    if (row < 0) continue;
    sys.column_of[a] = sys.first_row + row;
    sys.row_particle[row] = static_cast<std::int32_t>(a);
    ++found;
  }
  if (found != sys.rows()) throw std::logic_error("number_unknowns: the owned particles changed");
}

void assemble_pressure_system(const NeighbourList& list, const ParticleStore& s,
                              const std::vector<double>& divergence,
                              const std::vector<double>& dummy_offset, double dt,
                              double density, double eta2_factor, std::int64_t reference_id,
                              PressureSystem& sys, const PressureOptions& options) {
  if (sys.column_of.size() != s.size()) throw std::logic_error("PPE columns of the ghosts missing");
  sys.reference_row = reference_id >= 0 && reference_id < static_cast<std::int64_t>(sys.row_of_id.size())
                          ? sys.row_of_id[reference_id] : -1;
  const std::size_t rows = sys.rows();
  // Room for the diagonal plus one entry per neighbour; rows are compacted afterwards.
  // (twice that with interpolated dummies: a dummy neighbour may add two edge columns).
  const bool partners = std::any_of(s.partner.begin(), s.partner.end(), [](std::int32_t q) { return q >= 0; });
  std::vector<std::int64_t>& capacity = sys.capacity;
  capacity.assign(rows + 1, 0);
  for (std::size_t r = 0; r < rows; ++r) {
    const auto a = sys.row_particle[r];
    capacity[r + 1] = capacity[r] + (partners ? 2 : 1) * (list.offset[a + 1] - list.offset[a]) + 1;
  }
  std::vector<std::int32_t>& column = sys.wide_column;
  std::vector<double>& value = sys.wide_value;
  resize_with_headroom(column, capacity[rows]);
  resize_with_headroom(value, capacity[rows]);
  sys.row_size.resize(rows);
  sys.rhs.resize(rows);
  sys.source_row.resize(rows);
  const Renormalisation* L = options.laplacian_correction;
  const WallStencil* walls = options.wall_stencil;
  if (walls && walls->row_of.size() < s.size()) throw std::logic_error("wall stencil out of date");
#pragma omp parallel
  {
    std::vector<std::pair<std::int32_t, double>> entries;
#pragma omp for schedule(static)
    for (std::size_t r = 0; r < rows; ++r) {
      const std::int32_t a = sys.row_particle[r];
      const std::int32_t own_column = sys.first_row + static_cast<std::int32_t>(r);
      entries.clear();
      double diagonal = 0;
      const bool wall_row = walls && s.kind[a] != Kind::fluid;
      if (wall_row) {
        // Adami et al. (2012) Eq. 27 as a row of the system.
        const std::int32_t i = walls->row_of[a];
        const double sum = i >= 0 ? walls->weight_sum[i] : 0.0;
        double rhs = 0;
        if (sum > 0) {
          const double c = options.wall_row_scale / sum;
          double moment_x = 0;
          for (std::int64_t k = walls->offset[i]; k < walls->offset[i + 1]; ++k) {
            entries.emplace_back(sys.column_of[walls->fluid[k]], -c * walls->weight[k]);
            moment_x += walls->weight[k] * walls->dx[k];
          }
          diagonal = options.wall_row_scale;
          rhs = c * density * options.body_force_x * moment_x;
        } else if (s.kind[a] == Kind::dummy) {
          // Out of every fluid particle's reach: follows its edge particle (p_w = p_edge).
          diagonal = options.wall_row_scale;
          entries.emplace_back(sys.column_of[s.owner[a]], -options.wall_row_scale);
        } else {
          // An edge particle with no fluid in reach is in no fluid row either: p_w = 0.
          diagonal = options.wall_row_scale;
        }
        sys.rhs[r] = rhs;
        sys.source_row[r] = 0;
      } else {
        double offset_source = 0;
        for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
          const std::int32_t b = list.index[k];
          const double eta2 = pair_eta2(eta2_factor, pair_smoothing_length(s.h[a], s.h[b]));
          const double w = -(L ? corrected_laplacian_weight(*L, a, list.dx[k], list.dy[k], list.F[k],
                                                            list.r2[k], eta2, s.volume[b], density)
                               : laplacian_weight(list.F[k], list.r2[k], eta2, s.volume[b], density));
          // A dummy that is not an unknown takes its edge particle's pressure plus an offset.
          const bool tied = sys.column_of[b] < 0;
          if (tied) offset_source += w * dummy_offset[b];
          if (tied && s.partner[b] >= 0) {
            // ... or the pressure interpolated between two edge particles (at_dummy_source).
            diagonal += w;
            const double share[2] = {s.owner_weight[b], 1 - s.owner_weight[b]};
            const std::int32_t edge_column[2] = {sys.column_of[s.owner[b]], sys.column_of[s.partner[b]]};
            for (int e = 0; e < 2; ++e) {
              if (edge_column[e] == own_column) diagonal -= w * share[e];
              else entries.emplace_back(edge_column[e], -w * share[e]);
            }
            continue;
          }
          const std::int32_t b_column = tied ? sys.column_of[s.owner[b]] : sys.column_of[b];
          if (b_column == own_column) continue;  // p_a - p_a: no coupling
          diagonal += w;
          entries.emplace_back(b_column, -w);
        }
        sys.rhs[r] = -divergence[a] / dt + offset_source;
        sys.source_row[r] = 1;
      }
      std::sort(entries.begin(), entries.end());
      if (static_cast<std::int32_t>(r) == sys.reference_row) {
        // Keep the real equation for the compatibility correction, then pin p_ref = 0
        // (diagonal kept so the row is scaled like its neighbours for the AMG hierarchy).
        sys.reference_equation = entries;
        sys.reference_equation.emplace_back(own_column, diagonal);
        sys.reference_rhs = sys.rhs[r];
        sys.reference_is_source = sys.source_row[r] != 0;
        sys.rhs[r] = 0;
        entries.clear();
      }
      std::int64_t out = capacity[r];
      column[out] = own_column;
      value[out++] = diagonal;
      for (std::size_t e = 0; e < entries.size(); ++e) {
        if (out > capacity[r] + 1 && column[out - 1] == entries[e].first) {
          value[out - 1] += entries[e].second;  // two dummies sharing an edge particle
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
  resize_with_headroom(sys.column, sys.row_offset[rows]);
  resize_with_headroom(sys.value, sys.row_offset[rows]);
#pragma omp parallel for schedule(static)
  for (std::size_t r = 0; r < rows; ++r) {
    std::copy_n(column.begin() + capacity[r], sys.row_size[r], sys.column.begin() + sys.row_offset[r]);
    std::copy_n(value.begin() + capacity[r], sys.row_size[r], sys.value.begin() + sys.row_offset[r]);
  }
}

namespace {
// The preconditioner "set-up" BiCGSTAB calls on every solve: the hierarchy is built explicitly
// in build_hierarchy() and otherwise kept.
HYPRE_Int keep_hierarchy(HYPRE_Solver, HYPRE_ParCSRMatrix, HYPRE_ParVector, HYPRE_ParVector) {
  return 0;
}
}  // namespace

struct PressureSolver::Hypre {
  HYPRE_IJMatrix hierarchy_matrix = nullptr;  // the matrix the hierarchy was built from
  HYPRE_Solver amg = nullptr, krylov = nullptr;
};

PressureSolver::PressureSolver(MPI_Comm comm, const PpeParams& params)
    : comm_(comm), params_(params), hypre_(std::make_unique<Hypre>()) {}

PressureSolver::~PressureSolver() { release_hierarchy(); }

void PressureSolver::release_hierarchy() {
  // Called from the destructor too: release quietly (a failure here cannot be acted on).
  if (hypre_->krylov) HYPRE_ParCSRBiCGSTABDestroy(hypre_->krylov);
  if (hypre_->amg) HYPRE_BoomerAMGDestroy(hypre_->amg);
  if (hypre_->hierarchy_matrix) HYPRE_IJMatrixDestroy(hypre_->hierarchy_matrix);
  *hypre_ = Hypre{};
  hierarchy_unknowns_ = 0;
}

void PressureSolver::invalidate() {
  release_hierarchy();
  uniform_response_.clear();
}

bool PressureSolver::rebuild_due(std::size_t unknowns) const {
  if (!hypre_->amg || hierarchy_unknowns_ != unknowns) return true;
  if (steps_since_rebuild_ >= std::max(params_.amg_reuse_steps, 1)) return true;
  return last_iterations_ > params_.amg_rebuild_factor * std::max(iterations_after_rebuild_, 1);
}

void PressureSolver::build_hierarchy() {
  HYPRE_Solver& amg = hypre_->amg;
  ISPH_HYPRE(HYPRE_BoomerAMGCreate(&amg));
  ISPH_HYPRE(HYPRE_BoomerAMGSetCoarsenType(amg, params_.amg_coarsen_type));
  ISPH_HYPRE(HYPRE_BoomerAMGSetInterpType(amg, params_.amg_interp_type));
  ISPH_HYPRE(HYPRE_BoomerAMGSetPMaxElmts(amg, params_.amg_pmax));
  ISPH_HYPRE(HYPRE_BoomerAMGSetStrongThreshold(amg, params_.amg_strong_threshold));
  ISPH_HYPRE(HYPRE_BoomerAMGSetAggNumLevels(amg, params_.amg_aggressive_levels));
  if (params_.amg_relax_type >= 0) HYPRE_BoomerAMGSetRelaxType(amg, params_.amg_relax_type);
  ISPH_HYPRE(HYPRE_BoomerAMGSetMaxIter(amg, 1));  // one V-cycle per preconditioner application
  ISPH_HYPRE(HYPRE_BoomerAMGSetTol(amg, 0.0));
  ISPH_HYPRE(HYPRE_BoomerAMGSetPrintLevel(amg, 0));
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABCreate(comm_, &hypre_->krylov));
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetTol(hypre_->krylov, params_.tolerance));
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetMaxIter(hypre_->krylov, params_.max_iterations));
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetLogging(hypre_->krylov, 1));
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetPrecond(hypre_->krylov, HYPRE_BoomerAMGSolve, keep_hierarchy, amg));
}

void PressureSolver::share_reference_equation(const PressureSystem& sys) {
  // Flattened as [rhs, source weight, column, coefficient, column, coefficient, ...] by the
  // rank holding it (source weight 1 for a divergence row, 0 for a wall extrapolation row).
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  int holder = sys.reference_row >= 0 ? rank : std::numeric_limits<int>::max();
  MPI_Allreduce(MPI_IN_PLACE, &holder, 1, MPI_INT, MPI_MIN, comm_);
  if (holder == std::numeric_limits<int>::max())
    throw std::logic_error("pressure reference particle not found on any rank");
  int length = 0;
  if (sys.reference_row >= 0) {
    reference_terms_.assign({sys.reference_rhs, sys.reference_is_source ? 1.0 : 0.0});
    for (const auto& [column, coefficient] : sys.reference_equation)
      reference_terms_.insert(reference_terms_.end(), {static_cast<double>(column), coefficient});
    length = static_cast<int>(reference_terms_.size());
  }
  MPI_Bcast(&length, 1, MPI_INT, holder, comm_);
  reference_terms_.resize(length);
  MPI_Bcast(reference_terms_.data(), length, MPI_DOUBLE, holder, comm_);
}

SolveStats PressureSolver::solve(const PressureSystem& sys, std::vector<double>& pressure) {
  SolveStats stats;
  const HYPRE_BigInt rows = static_cast<HYPRE_BigInt>(sys.rows());
  if (pressure.size() != sys.rows()) throw std::logic_error("pressure vector of the wrong size");
  const HYPRE_BigInt lower = sys.first_row, upper = sys.first_row + rows - 1;
  double t0 = omp_get_wtime();

  HYPRE_IJMatrix A;
  ISPH_HYPRE(HYPRE_IJMatrixCreate(comm_, lower, upper, lower, upper, &A));
  ISPH_HYPRE(HYPRE_IJMatrixSetObjectType(A, HYPRE_PARCSR));
  // Exact sizes of each row's local (diagonal-block) and off-rank parts: hypre then writes the
  // values straight into its CSR arrays, with no auxiliary row storage to grow and copy.
  std::vector<HYPRE_Int>& sizes = sizes_;
  sizes.assign(sys.row_size.begin(), sys.row_size.end());
  diag_sizes_.resize(rows);
  offd_sizes_.resize(rows);
#pragma omp parallel for schedule(static)
  for (HYPRE_BigInt r = 0; r < rows; ++r) {
    HYPRE_Int local = 0;
    for (std::int64_t k = sys.row_offset[r]; k < sys.row_offset[r + 1]; ++k)
      local += sys.column[k] >= lower && sys.column[k] <= upper;
    diag_sizes_[r] = local;
    offd_sizes_[r] = sys.row_size[r] - local;
  }
  ISPH_HYPRE(HYPRE_IJMatrixSetDiagOffdSizes(A, diag_sizes_.data(), offd_sizes_.data()));
  ISPH_HYPRE(HYPRE_IJMatrixInitialize(A));
  std::vector<HYPRE_BigInt>& row_ids = row_ids_;
  row_ids.resize(rows);
  for (HYPRE_BigInt r = 0; r < rows; ++r) row_ids[r] = lower + r;
  // The columns go to hypre as they are when its index type is ours (Debian: 32-bit), else as
  // a widened copy.
  const HYPRE_BigInt* columns = nullptr;
  if constexpr (std::is_same_v<HYPRE_BigInt, std::int32_t>) {
    columns = sys.column.data();
  } else {
    columns_.assign(sys.column.begin(), sys.column.end());
    columns = columns_.data();
  }
  ISPH_HYPRE(HYPRE_IJMatrixSetValues(A, static_cast<HYPRE_Int>(rows), sizes.data(), row_ids.data(), columns,
                          sys.value.data()));
  ISPH_HYPRE(HYPRE_IJMatrixAssemble(A));
  HYPRE_ParCSRMatrix parcsr_A;
  ISPH_HYPRE(HYPRE_IJMatrixGetObject(A, reinterpret_cast<void**>(&parcsr_A)));

  HYPRE_IJVector b, x;
  ISPH_HYPRE(HYPRE_IJVectorCreate(comm_, lower, upper, &b));
  ISPH_HYPRE(HYPRE_IJVectorSetObjectType(b, HYPRE_PARCSR));
  ISPH_HYPRE(HYPRE_IJVectorInitialize(b));
  ISPH_HYPRE(HYPRE_IJVectorSetValues(b, static_cast<HYPRE_Int>(rows), row_ids.data(), sys.rhs.data()));
  ISPH_HYPRE(HYPRE_IJVectorAssemble(b));
  ISPH_HYPRE(HYPRE_IJVectorCreate(comm_, lower, upper, &x));
  ISPH_HYPRE(HYPRE_IJVectorSetObjectType(x, HYPRE_PARCSR));
  ISPH_HYPRE(HYPRE_IJVectorInitialize(x));
  ISPH_HYPRE(HYPRE_IJVectorSetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), pressure.data()));
  ISPH_HYPRE(HYPRE_IJVectorAssemble(x));
  HYPRE_ParVector par_b, par_x;
  ISPH_HYPRE(HYPRE_IJVectorGetObject(b, reinterpret_cast<void**>(&par_b)));
  ISPH_HYPRE(HYPRE_IJVectorGetObject(x, reinterpret_cast<void**>(&par_x)));
  stats.transfer_seconds = omp_get_wtime() - t0;

  std::vector<double>& guess = guess_;
  guess = pressure;
  auto run_solve = [&] {
    // HYPRE_ERROR_CONV (the iteration limit reached) is the solver's own business: its residual
    // is tested below. That bit alone is cleared; any other error is a failure.
    HYPRE_Int code = HYPRE_ParCSRBiCGSTABSolve(hypre_->krylov, parcsr_A, par_b, par_x);
    if (code & HYPRE_ERROR_CONV) {
      HYPRE_ClearError(HYPRE_ERROR_CONV);
      code &= ~HYPRE_ERROR_CONV;
    }
    check_hypre(code, "HYPRE_ParCSRBiCGSTABSolve");
    HYPRE_Int iterations = 0;
    ISPH_HYPRE(HYPRE_ParCSRBiCGSTABGetNumIterations(hypre_->krylov, &iterations));
    HYPRE_Real residual = 0;
    ISPH_HYPRE(HYPRE_ParCSRBiCGSTABGetFinalRelativeResidualNorm(hypre_->krylov, &residual));
    stats.iterations += iterations;
    stats.relative_residual = std::max(stats.relative_residual, static_cast<double>(residual));
  };
  // Builds a hierarchy for A when due; returns whether the first solve converged.
  auto first_solve = [&](bool rebuild) {
    const double t1 = omp_get_wtime();
    if (rebuild) {
      release_hierarchy();
      build_hierarchy();
      ISPH_HYPRE(HYPRE_BoomerAMGSetup(hypre_->amg, parcsr_A, par_b, par_x));
      hypre_->hierarchy_matrix = A;
      hierarchy_unknowns_ = sys.rows();
      steps_since_rebuild_ = 0;
      uniform_response_.clear();
      stats.rebuilt = true;
    }
    ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetup(hypre_->krylov, parcsr_A, par_b, par_x));  // Krylov work space
    const double t2 = omp_get_wtime();
    stats.setup_seconds += t2 - t1;
    stats.iterations = 0;
    stats.relative_residual = 0;
    run_solve();
    stats.solve_seconds += omp_get_wtime() - t2;
    return std::isfinite(stats.relative_residual) && stats.relative_residual <= params_.tolerance;
  };
  if (!first_solve(rebuild_due(sys.rows())) && !stats.rebuilt) {
    // A stale hierarchy may be the reason: start again from the same guess with a fresh one.
    ISPH_HYPRE(HYPRE_IJVectorSetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), guess.data()));
    first_solve(true);
  }
  stats.first_solve_iterations = stats.iterations;
  ISPH_HYPRE(HYPRE_IJVectorGetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), pressure.data()));

  // Compatibility. The rows sum to zero, but the matrix is not symmetric, so the source is
  // compatible only up to an unknown left null vector; pinning p_ref alone would leave that
  // mismatch as a point source at the reference particle, whose pressure spreads along the
  // channel in proportion to its length. Solve once more with a uniform unit source g (same
  // hierarchy), and add the multiple alpha of it that satisfies the reference row's own
  // equation: then every row holds with the mismatch spread as a uniform source alpha.
  // The residual of p + alpha g is at most r_p |b| + |alpha| r_g |1|, so g needs only the
  // relative residual (tol - r_p) |b| / (|alpha| |1|); with alpha small and g warm-started from the
  // last step that is often met with no iteration at all. alpha is not known before g, so the
  // last step's |alpha| sets the target and the solve is continued if the bound fails.
  // g and the last alpha are reset with the hierarchy, and writing a restart resets both
  // (invalidate), so a restarted run repeats the same solves.
  const double t3 = omp_get_wtime();
  double first_residual = stats.relative_residual;
  if (uniform_response_.size() != pressure.size()) {
    uniform_response_.assign(rows, 0.0);
    last_alpha_ = 0;
  }
  // The uniform source acts on the divergence rows only (wall extrapolation rows have none).
  std::vector<double>& ones = ones_;
  ones.assign(sys.source_row.begin(), sys.source_row.end());
  if (sys.reference_row >= 0) ones[sys.reference_row] = 0.0;
  double source_rows = 0;
  for (double w : ones) source_rows += w;
  MPI_Allreduce(MPI_IN_PLACE, &source_rows, 1, MPI_DOUBLE, MPI_SUM, comm_);
  double rhs_norm = 0;
  for (double v : sys.rhs) rhs_norm += v * v;
  MPI_Allreduce(MPI_IN_PLACE, &rhs_norm, 1, MPI_DOUBLE, MPI_SUM, comm_);
  rhs_norm = std::sqrt(rhs_norm);
  const double ones_norm = std::sqrt(source_rows);
  share_reference_equation(sys);
  ISPH_HYPRE(HYPRE_IJVectorSetValues(b, static_cast<HYPRE_Int>(rows), row_ids.data(), ones.data()));
  double alpha = 0, response_residual = 0;
  auto uniform_solve = [&](double alpha_scale) {
    // What is left of the tolerance after the first solve, with a margin for a changing alpha.
    const double budget = std::max(params_.tolerance - first_residual, 1e-3 * params_.tolerance);
    const double target =
        alpha_scale > 0 ? std::clamp(0.5 * budget * rhs_norm / (alpha_scale * ones_norm),
                                     1e-3 * params_.tolerance, 1e-2)
                        : params_.tolerance;
    ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetTol(hypre_->krylov, target));
    ISPH_HYPRE(HYPRE_IJVectorSetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), uniform_response_.data()));
    stats.relative_residual = 0;
    run_solve();
    response_residual = stats.relative_residual;
    ISPH_HYPRE(HYPRE_IJVectorGetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), uniform_response_.data()));
    // The reference row's equation applied to p and g, each rank adding the columns it holds.
    double row_of[2] = {0, 0};
    for (std::size_t e = 2; e < reference_terms_.size(); e += 2) {
      const HYPRE_BigInt column = static_cast<HYPRE_BigInt>(reference_terms_[e]);
      if (column < lower || column > upper) continue;
      row_of[0] += reference_terms_[e + 1] * pressure[column - lower];
      row_of[1] += reference_terms_[e + 1] * uniform_response_[column - lower];
    }
    MPI_Allreduce(MPI_IN_PLACE, row_of, 2, MPI_DOUBLE, MPI_SUM, comm_);
    alpha = (reference_terms_[0] - row_of[0]) / (row_of[1] - reference_terms_[1]);
  };
  auto combined_residual = [&] {
    return first_residual + std::fabs(alpha) * response_residual * ones_norm / std::max(rhs_norm, 1e-300);
  };
  uniform_solve(std::fabs(last_alpha_));
  if (!(combined_residual() <= params_.tolerance)) uniform_solve(std::fabs(alpha));
  if (!(combined_residual() <= params_.tolerance)) {
    // The first solve left too little of the tolerance for g: continue it (warm) to a quarter
    // of the tolerance, then solve for g once more.
    ISPH_HYPRE(HYPRE_IJVectorSetValues(b, static_cast<HYPRE_Int>(rows), row_ids.data(), sys.rhs.data()));
    ISPH_HYPRE(HYPRE_IJVectorSetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), pressure.data()));
    ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetTol(hypre_->krylov, 0.25 * params_.tolerance));
    stats.relative_residual = 0;
    run_solve();
    first_residual = stats.relative_residual;
    ISPH_HYPRE(HYPRE_IJVectorGetValues(x, static_cast<HYPRE_Int>(rows), row_ids.data(), pressure.data()));
    ISPH_HYPRE(HYPRE_IJVectorSetValues(b, static_cast<HYPRE_Int>(rows), row_ids.data(), ones.data()));
    uniform_solve(std::fabs(alpha));
  }
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetTol(hypre_->krylov, params_.tolerance));
  for (std::size_t r = 0; r < pressure.size(); ++r) pressure[r] += alpha * uniform_response_[r];
  stats.uniform_source = last_alpha_ = alpha;
  stats.relative_residual = combined_residual();
  const double t4 = omp_get_wtime();
  stats.solve_seconds += t4 - t3;
  stats.converged = std::isfinite(stats.relative_residual) &&
                    stats.relative_residual <= params_.tolerance && std::isfinite(alpha);
  if (stats.rebuilt) iterations_after_rebuild_ = stats.first_solve_iterations;
  last_iterations_ = stats.first_solve_iterations;
  ++steps_since_rebuild_;
  ISPH_HYPRE(HYPRE_IJVectorDestroy(b));
  ISPH_HYPRE(HYPRE_IJVectorDestroy(x));
  if (A != hypre_->hierarchy_matrix) HYPRE_IJMatrixDestroy(A);
  if (!stats.converged) invalidate();
  stats.transfer_seconds += omp_get_wtime() - t4;
  return stats;
}

}  // namespace isph

