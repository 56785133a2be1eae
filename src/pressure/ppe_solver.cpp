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

namespace {
// One row of the system before it is written: the diagonal and the off-diagonal entries
// (column, coefficient), the right-hand side and whether it is a divergence row.
struct RowEquation {
  std::vector<std::pair<std::int32_t, double>> entries;
  double diagonal = 0;
  double rhs = 0;
  bool source = true;
  void clear() { entries.clear(); diagonal = 0; rhs = 0; source = true; }
};

// Room for the diagonal plus one entry per neighbour in each row; rows are compacted
// afterwards (twice that with interpolated dummies: a dummy neighbour may add two edge columns).
void reserve_rows(const NeighbourList& list, const ParticleStore& s, PressureSystem& sys) {
  const std::size_t rows = sys.rows();
  const bool partners = std::any_of(s.partner.begin(), s.partner.end(), [](std::int32_t q) { return q >= 0; });
  sys.capacity.assign(rows + 1, 0);
  for (std::size_t r = 0; r < rows; ++r) {
    const auto a = sys.row_particle[r];
    sys.capacity[r + 1] = sys.capacity[r] + (partners ? 2 : 1) * (list.offset[a + 1] - list.offset[a]) + 1;
  }
  resize_with_headroom(sys.wide_column, sys.capacity[rows]);
  resize_with_headroom(sys.wide_value, sys.capacity[rows]);
  sys.row_size.resize(rows);
  sys.rhs.resize(rows);
  sys.source_row.resize(rows);
}

// A wall particle's row with extrapolated walls: Adami et al. (2012) Eq. 27.
void wall_row(const ParticleStore& s, std::int32_t a, double density, const PressureSystem& sys,
              const PressureOptions& options, RowEquation& row) {
  const WallStencil& walls = *options.wall_stencil;
  const std::int32_t i = walls.row_of[a];
  const double sum = i >= 0 ? walls.weight_sum[i] : 0.0;
  row.source = false;
  row.diagonal = options.wall_row_scale;
  if (sum > 0) {
    const double c = options.wall_row_scale / sum;
    double moment_x = 0, moment_y = 0;
    for (std::int64_t k = walls.offset[i]; k < walls.offset[i + 1]; ++k) {
      row.entries.emplace_back(sys.column_of[walls.fluid[k]], -c * walls.weight[k]);
      moment_x += walls.weight[k] * walls.dx[k];
      moment_y += walls.weight[k] * walls.dy[k];
    }
    row.rhs = c * density * (options.body_force_x * moment_x + options.body_force_y * moment_y);
  } else if (s.kind[a] == Kind::dummy) {
    // Out of every fluid particle's reach: follows its edge particle (p_w = p_edge).
    row.entries.emplace_back(sys.column_of[s.owner[a]], -options.wall_row_scale);
  }
  // else an edge particle with no fluid in reach is in no fluid row either: p_w = 0.
}

// A fluid (or edge) particle's row: the Laplacian of Eq. 13 against the source of Eq. 7.
// h and volume: the resolution fields as particles/resolution.hpp hands them over.
template <class H, class V>
void laplacian_row(const NeighbourList& list, const ParticleStore& s, H h, V volume, std::int32_t a,
                   std::int32_t own_column, const std::vector<double>& divergence,
                   const std::vector<double>& dummy_offset, double dt, double density,
                   double eta2_factor, const PressureSystem& sys, const Renormalisation* L,
                   RowEquation& row) {
  const double inv_density = 1.0 / density;
  double offset_source = 0, diagonal = 0;  // locals: row.entries grows in the loop
  for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
    const std::int32_t b = list.index[k];
    const double eta2 = pair_eta2(eta2_factor, pair_smoothing_length(h[a], h[b]));
    const double w = -(L ? corrected_laplacian_weight(*L, a, list.dx[k], list.dy[k], list.F[k],
                                                      list.r2[k], eta2, volume[b], inv_density)
                         : laplacian_weight(list.F[k], list.r2[k], eta2, volume[b], inv_density));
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
        else row.entries.emplace_back(edge_column[e], -w * share[e]);
      }
      continue;
    }
    const std::int32_t b_column = tied ? sys.column_of[s.owner[b]] : sys.column_of[b];
    if (b_column == own_column) continue;  // p_a - p_a: no coupling
    diagonal += w;
    row.entries.emplace_back(b_column, -w);
  }
  row.diagonal = diagonal;
  row.rhs = -divergence[a] / dt + offset_source;
  row.source = true;
}

// Keeps the reference row's real equation for the compatibility correction, then pins
// p_ref = 0 (diagonal kept so the row is scaled like its neighbours for the AMG hierarchy).
void pin_reference_row(std::int32_t own_column, RowEquation& row, PressureSystem& sys) {
  sys.reference_equation = row.entries;
  sys.reference_equation.emplace_back(own_column, row.diagonal);
  sys.reference_rhs = row.rhs;
  sys.reference_is_source = row.source;
  row.rhs = 0;
  row.entries.clear();
}

// Writes row r (diagonal first, then the sorted entries, equal columns summed) into its
// reserved room.
void write_row(std::size_t r, std::int32_t own_column, const RowEquation& row, PressureSystem& sys) {
  const std::int64_t start = sys.capacity[r];
  std::int64_t out = start;
  sys.wide_column[out] = own_column;
  sys.wide_value[out++] = row.diagonal;
  for (const auto& [column, coefficient] : row.entries) {
    if (out > start + 1 && sys.wide_column[out - 1] == column) {
      sys.wide_value[out - 1] += coefficient;  // two dummies sharing an edge particle
    } else {
      sys.wide_column[out] = column;
      sys.wide_value[out++] = coefficient;
    }
  }
  sys.row_size[r] = static_cast<std::int32_t>(out - start);
  sys.rhs[r] = row.rhs;
  sys.source_row[r] = row.source ? 1 : 0;
}

// Moves the rows from their reserved room into contiguous CSR arrays.
void compact_rows(PressureSystem& sys) {
  const std::size_t rows = sys.rows();
  sys.row_offset.resize(rows + 1);
  sys.row_offset[0] = 0;
  for (std::size_t r = 0; r < rows; ++r) sys.row_offset[r + 1] = sys.row_offset[r] + sys.row_size[r];
  resize_with_headroom(sys.column, sys.row_offset[rows]);
  resize_with_headroom(sys.value, sys.row_offset[rows]);
#pragma omp parallel for schedule(static)
  for (std::size_t r = 0; r < rows; ++r) {
    std::copy_n(sys.wide_column.begin() + sys.capacity[r], sys.row_size[r], sys.column.begin() + sys.row_offset[r]);
    std::copy_n(sys.wide_value.begin() + sys.capacity[r], sys.row_size[r], sys.value.begin() + sys.row_offset[r]);
  }
}
}  // namespace

void assemble_pressure_system(const NeighbourList& list, const ParticleStore& s,
                              const std::vector<double>& divergence,
                              const std::vector<double>& dummy_offset, double dt,
                              double density, double eta2_factor, std::int64_t reference_id,
                              PressureSystem& sys, const PressureOptions& options) {
  if (sys.column_of.size() != s.size()) throw std::logic_error("PPE columns of the ghosts missing");
  if (options.wall_stencil && options.wall_stencil->row_of.size() < s.size())
    throw std::logic_error("wall stencil out of date");
  sys.reference_row = reference_id >= 0 && reference_id < static_cast<std::int64_t>(sys.row_of_id.size())
                          ? sys.row_of_id[reference_id] : -1;
  reserve_rows(list, s, sys);
  const std::size_t rows = sys.rows();
  visit_resolution(s.h, s.volume, [&](auto h, auto volume) {
#pragma omp parallel
    {
      RowEquation row;
#pragma omp for schedule(static)
      for (std::size_t r = 0; r < rows; ++r) {
        const std::int32_t a = sys.row_particle[r];
        const std::int32_t own_column = sys.first_row + static_cast<std::int32_t>(r);
        row.clear();
        if (options.wall_stencil && s.kind[a] != Kind::fluid)
          wall_row(s, a, density, sys, options, row);
        else
          laplacian_row(list, s, h, volume, a, own_column, divergence, dummy_offset, dt, density,
                        eta2_factor, sys, options.laplacian_correction, row);
        std::sort(row.entries.begin(), row.entries.end());
        if (static_cast<std::int32_t>(r) == sys.reference_row) pin_reference_row(own_column, row, sys);
        write_row(r, own_column, row, sys);
      }
    }
  });
  compact_rows(sys);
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
  // The present solve's matrix and vectors (created by load_system, released by release_system).
  HYPRE_IJMatrix A = nullptr;
  HYPRE_IJVector b = nullptr, x = nullptr;
  HYPRE_ParCSRMatrix par_A = nullptr;
  HYPRE_ParVector par_b = nullptr, par_x = nullptr;
};

PressureSolver::PressureSolver(MPI_Comm comm, const PpeParams& params)
    : comm_(comm), params_(params), hypre_(std::make_unique<Hypre>()) {}

PressureSolver::~PressureSolver() {
  release_system();
  release_hierarchy();
}

void PressureSolver::release_hierarchy() {
  // Called from the destructor too: release quietly (a failure here cannot be acted on).
  if (hypre_->krylov) HYPRE_ParCSRBiCGSTABDestroy(hypre_->krylov);
  if (hypre_->amg) HYPRE_BoomerAMGDestroy(hypre_->amg);
  if (hypre_->hierarchy_matrix && hypre_->hierarchy_matrix != hypre_->A)
    HYPRE_IJMatrixDestroy(hypre_->hierarchy_matrix);
  hypre_->krylov = hypre_->amg = nullptr;
  hypre_->hierarchy_matrix = nullptr;
  hierarchy_unknowns_ = 0;
}

void PressureSolver::release_system() {
  // The matrix stays alive while a hierarchy built from it is kept.
  if (hypre_->b) HYPRE_IJVectorDestroy(hypre_->b);
  if (hypre_->x) HYPRE_IJVectorDestroy(hypre_->x);
  if (hypre_->A && hypre_->A != hypre_->hierarchy_matrix) HYPRE_IJMatrixDestroy(hypre_->A);
  hypre_->A = nullptr;
  hypre_->b = hypre_->x = nullptr;
  hypre_->par_A = nullptr;
  hypre_->par_b = hypre_->par_x = nullptr;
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
  if (params_.amg_relax_type >= 0) ISPH_HYPRE(HYPRE_BoomerAMGSetRelaxType(amg, params_.amg_relax_type));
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

void PressureSolver::load_system(const PressureSystem& sys, const std::vector<double>& pressure) {
  const HYPRE_BigInt rows = static_cast<HYPRE_BigInt>(sys.rows());
  const HYPRE_BigInt lower = sys.first_row, upper = sys.first_row + rows - 1;
  release_system();
  HYPRE_IJMatrix& A = hypre_->A;
  ISPH_HYPRE(HYPRE_IJMatrixCreate(comm_, lower, upper, lower, upper, &A));
  ISPH_HYPRE(HYPRE_IJMatrixSetObjectType(A, HYPRE_PARCSR));
  // Exact sizes of each row's local (diagonal-block) and off-rank parts: hypre then writes the
  // values straight into its CSR arrays, with no auxiliary row storage to grow and copy.
  sizes_.assign(sys.row_size.begin(), sys.row_size.end());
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
  row_ids_.resize(rows);
  for (HYPRE_BigInt r = 0; r < rows; ++r) row_ids_[r] = lower + r;
  // The columns go to hypre as they are when its index type is ours (Debian: 32-bit), else as
  // a widened copy.
  const HYPRE_BigInt* columns = nullptr;
  if constexpr (std::is_same_v<HYPRE_BigInt, std::int32_t>) {
    columns = sys.column.data();
  } else {
    columns_.assign(sys.column.begin(), sys.column.end());
    columns = columns_.data();
  }
  ISPH_HYPRE(HYPRE_IJMatrixSetValues(A, static_cast<HYPRE_Int>(rows), sizes_.data(), row_ids_.data(),
                                     columns, sys.value.data()));
  ISPH_HYPRE(HYPRE_IJMatrixAssemble(A));
  ISPH_HYPRE(HYPRE_IJMatrixGetObject(A, reinterpret_cast<void**>(&hypre_->par_A)));
  for (HYPRE_IJVector* v : {&hypre_->b, &hypre_->x}) {
    ISPH_HYPRE(HYPRE_IJVectorCreate(comm_, lower, upper, v));
    ISPH_HYPRE(HYPRE_IJVectorSetObjectType(*v, HYPRE_PARCSR));
    ISPH_HYPRE(HYPRE_IJVectorInitialize(*v));
  }
  set_vector(Vector::rhs, sys.rhs);
  set_vector(Vector::solution, pressure);
  ISPH_HYPRE(HYPRE_IJVectorAssemble(hypre_->b));
  ISPH_HYPRE(HYPRE_IJVectorAssemble(hypre_->x));
  ISPH_HYPRE(HYPRE_IJVectorGetObject(hypre_->b, reinterpret_cast<void**>(&hypre_->par_b)));
  ISPH_HYPRE(HYPRE_IJVectorGetObject(hypre_->x, reinterpret_cast<void**>(&hypre_->par_x)));
}

void PressureSolver::set_vector(Vector which, const std::vector<double>& values) {
  HYPRE_IJVector v = which == Vector::rhs ? hypre_->b : hypre_->x;
  ISPH_HYPRE(HYPRE_IJVectorSetValues(v, static_cast<HYPRE_Int>(row_ids_.size()), row_ids_.data(),
                                     values.data()));
}

void PressureSolver::get_solution(std::vector<double>& values) {
  ISPH_HYPRE(HYPRE_IJVectorGetValues(hypre_->x, static_cast<HYPRE_Int>(row_ids_.size()),
                                     row_ids_.data(), values.data()));
}

PressureSolver::KrylovResult PressureSolver::krylov_solve() {
  // HYPRE_ERROR_CONV (the iteration limit reached) is the solver's own business: the caller
  // tests the residual. That bit alone is cleared; any other error is a failure.
  HYPRE_Int code = HYPRE_ParCSRBiCGSTABSolve(hypre_->krylov, hypre_->par_A, hypre_->par_b, hypre_->par_x);
  if (code & HYPRE_ERROR_CONV) {
    HYPRE_ClearError(HYPRE_ERROR_CONV);
    code &= ~HYPRE_ERROR_CONV;
  }
  check_hypre(code, "HYPRE_ParCSRBiCGSTABSolve");
  KrylovResult result;
  HYPRE_Int iterations = 0;
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABGetNumIterations(hypre_->krylov, &iterations));
  HYPRE_Real residual = 0;
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABGetFinalRelativeResidualNorm(hypre_->krylov, &residual));
  result.iterations = iterations;
  result.relative_residual = residual;
  return result;
}

void PressureSolver::set_tolerance(double relative_residual) {
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetTol(hypre_->krylov, relative_residual));
}

bool PressureSolver::pressure_solve(bool rebuild, std::size_t unknowns, SolveStats& stats) {
  const double t1 = omp_get_wtime();
  if (rebuild) {
    release_hierarchy();
    build_hierarchy();
    ISPH_HYPRE(HYPRE_BoomerAMGSetup(hypre_->amg, hypre_->par_A, hypre_->par_b, hypre_->par_x));
    hypre_->hierarchy_matrix = hypre_->A;
    hierarchy_unknowns_ = unknowns;
    steps_since_rebuild_ = 0;
    uniform_response_.clear();
    stats.rebuilt = true;
  }
  ISPH_HYPRE(HYPRE_ParCSRBiCGSTABSetup(hypre_->krylov, hypre_->par_A, hypre_->par_b, hypre_->par_x));  // Krylov work space
  const double t2 = omp_get_wtime();
  stats.setup_seconds += t2 - t1;
  const KrylovResult result = krylov_solve();
  stats.iterations = result.iterations;
  stats.relative_residual = result.relative_residual;
  stats.solve_seconds += omp_get_wtime() - t2;
  return std::isfinite(stats.relative_residual) && stats.relative_residual <= params_.tolerance;
}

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
// g and the last alpha are reset with the hierarchy (and by invalidate), so a run replayed
// from the step that built the hierarchy repeats the same solves.
void PressureSolver::spread_incompatible_source(const PressureSystem& sys, std::vector<double>& pressure,
                                                SolveStats& stats) {
  const std::size_t rows = sys.rows();
  const HYPRE_BigInt lower = sys.first_row, upper = sys.first_row + static_cast<HYPRE_BigInt>(rows) - 1;
  double first_residual = stats.relative_residual;
  if (uniform_response_.size() != pressure.size()) {
    uniform_response_.assign(rows, 0.0);
    last_alpha_ = 0;
  }
  // The uniform source acts on the divergence rows only (wall extrapolation rows have none).
  ones_.assign(sys.source_row.begin(), sys.source_row.end());
  if (sys.reference_row >= 0) ones_[sys.reference_row] = 0.0;
  double source_rows = 0;
  for (double w : ones_) source_rows += w;
  MPI_Allreduce(MPI_IN_PLACE, &source_rows, 1, MPI_DOUBLE, MPI_SUM, comm_);
  double rhs_norm = 0;
  for (double v : sys.rhs) rhs_norm += v * v;
  MPI_Allreduce(MPI_IN_PLACE, &rhs_norm, 1, MPI_DOUBLE, MPI_SUM, comm_);
  rhs_norm = std::sqrt(rhs_norm);
  const double ones_norm = std::sqrt(source_rows);
  share_reference_equation(sys);
  set_vector(Vector::rhs, ones_);
  double alpha = 0, response_residual = 0;
  auto uniform_solve = [&](double alpha_scale) {
    // What is left of the tolerance after the first solve, with a margin for a changing alpha.
    const double budget = std::max(params_.tolerance - first_residual, 1e-3 * params_.tolerance);
    const double target =
        alpha_scale > 0 ? std::clamp(0.5 * budget * rhs_norm / (alpha_scale * ones_norm),
                                     1e-3 * params_.tolerance, 1e-2)
                        : params_.tolerance;
    set_tolerance(target);
    set_vector(Vector::solution, uniform_response_);
    const KrylovResult result = krylov_solve();
    stats.iterations += result.iterations;
    response_residual = result.relative_residual;
    get_solution(uniform_response_);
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
    set_vector(Vector::rhs, sys.rhs);
    set_vector(Vector::solution, pressure);
    set_tolerance(0.25 * params_.tolerance);
    const KrylovResult result = krylov_solve();
    stats.iterations += result.iterations;
    first_residual = result.relative_residual;
    get_solution(pressure);
    set_vector(Vector::rhs, ones_);
    uniform_solve(std::fabs(alpha));
  }
  set_tolerance(params_.tolerance);
  for (std::size_t r = 0; r < pressure.size(); ++r) pressure[r] += alpha * uniform_response_[r];
  stats.uniform_source = last_alpha_ = alpha;
  stats.relative_residual = combined_residual();
  stats.converged = std::isfinite(stats.relative_residual) &&
                    stats.relative_residual <= params_.tolerance && std::isfinite(alpha);
}

SolveStats PressureSolver::solve(const PressureSystem& sys, std::vector<double>& pressure) {
  if (pressure.size() != sys.rows()) throw std::logic_error("pressure vector of the wrong size");
  SolveStats stats;
  const double t0 = omp_get_wtime();
  load_system(sys, pressure);
  stats.transfer_seconds = omp_get_wtime() - t0;

  guess_ = pressure;
  if (!pressure_solve(rebuild_due(sys.rows()), sys.rows(), stats) && !stats.rebuilt) {
    // A stale hierarchy may be the reason: start again from the same guess with a fresh one.
    set_vector(Vector::solution, guess_);
    pressure_solve(true, sys.rows(), stats);
  }
  stats.first_solve_iterations = stats.iterations;
  get_solution(pressure);

  const double t3 = omp_get_wtime();
  spread_incompatible_source(sys, pressure, stats);
  const double t4 = omp_get_wtime();
  stats.solve_seconds += t4 - t3;

  if (stats.rebuilt) iterations_after_rebuild_ = stats.first_solve_iterations;
  last_iterations_ = stats.first_solve_iterations;
  ++steps_since_rebuild_;
  release_system();
  if (!stats.converged) invalidate();
  stats.transfer_seconds += omp_get_wtime() - t4;
  return stats;
}

}  // namespace isph
