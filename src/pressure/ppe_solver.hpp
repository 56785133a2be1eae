// Pressure Poisson equation (paper Eq. 7 with the Laplacian of Eq. 13 and the divergence of
// Eq. 11), assembled row by row into a hypre IJ/ParCSR matrix and solved with BiCGSTAB (Van der
// Vorst 1992, as in the paper) preconditioned by one BoomerAMG V-cycle.
//
// Unknowns: fluid and edge particles. A dummy particle takes its edge particle's pressure
// (section 2.3), so a dummy neighbour's coefficient goes to its owner's column: the matrix is
// not symmetric. With scheme.wall_pressure = 'extrapolated' every wall particle is an unknown
// instead, with an extrapolation row (PressureOptions) in place of a Laplacian row. Rows sum to
// zero (a periodic closed domain fixes p only up to a constant), so one reference row is
// replaced by p_ref = 0, and the part of the source that the singular system cannot take is
// spread uniformly over the divergence rows (see PressureSolver::solve).
#pragma once
#include <mpi.h>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <HYPRE_utilities.h>

#include "boundary/walls.hpp"
#include "input/parameters.hpp"
#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"
#include "sph/gradient_correction.hpp"
#include "util/memory.hpp"

namespace isph {

/// MPI and hypre initialised for the life of the object (one per process).
class ParallelEnvironment {
public:
  ParallelEnvironment(int* argc, char*** argv);
  ~ParallelEnvironment();
  ParallelEnvironment(const ParallelEnvironment&) = delete;
  ParallelEnvironment& operator=(const ParallelEnvironment&) = delete;
};

/// The assembled system in compressed rows. Local row r is particle row_particle[r] and global
/// row first_row + r; this rank holds rows first_row .. first_row + rows() - 1 of global_rows.
/// Columns are global rows (one rank: the same as local rows).
struct PressureSystem {
  // Row numbering by particle id, fixed between renumberings so that a reused AMG hierarchy
  // (built for one numbering) stays valid when the particle store is re-sorted in between.
  std::vector<std::int32_t> row_of_id;      // particle id -> local row (-1: dummy or not owned)
  std::vector<std::int32_t> row_particle;   // local row -> particle index
  std::vector<std::int32_t> column_of;      // particle index -> global column (-1: dummy);
                                            // ghosts' entries come with the halo exchange
  std::int32_t first_row = 0;
  std::int64_t global_rows = 0;
  std::vector<std::int32_t> row_size;       // nonzeros in each row
  std::vector<std::int64_t> row_offset;     // start of each row in column/value
  std::vector<std::int32_t> column;
  std::vector<double> value;
  std::vector<double> rhs;
  std::vector<std::uint8_t> source_row;     // 1: a divergence (PPE) row; 0: a wall extrapolation row
  std::int32_t reference_row = -1;          // local row pinned to p = 0 (-1: on another rank)
  std::vector<std::pair<std::int32_t, double>> reference_equation;  // the row that p_ref = 0 replaced
  double reference_rhs = 0;
  bool reference_is_source = true;          // the reference row is a divergence row
  // Scratch of the assembly (rows with room for every neighbour before compaction).
  std::vector<std::int64_t> capacity;
  std::vector<std::int32_t> wide_column;
  std::vector<double> wide_value;
  std::size_t rows() const { return row_particle.size(); }
  std::size_t held_bytes() const {
    return isph::held_bytes(row_of_id, row_particle, column_of, row_size, row_offset, column, value,
                            rhs, source_row, reference_equation, capacity, wide_column,
                            wide_value);
  }
};

/// Numbers the unknowns: the owned (first `owned`) fluid and edge particles. With `renumber`
/// (or on first use) the rows follow the present storage order, cell order after a sort, and
/// this rank's rows follow those of the lower ranks of `comm`; otherwise each particle keeps
/// its row (the owned set must not have changed). Sets column_of for the owned particles.
/// With `wall_unknowns` every wall particle (dummies too) is an unknown (extrapolated walls).
void number_unknowns(const ParticleStore& particles, std::size_t owned, bool renumber,
                     MPI_Comm comm, PressureSystem& system, bool wall_unknowns = false);

/// What the scheme adds to the plain assembly of Eq. 13.
struct PressureOptions {
  const Renormalisation* laplacian_correction = nullptr;  // corrected Laplacian weights
  // Extrapolated walls (Adami et al. 2012 Eq. 27): wall particles' rows are
  //   s [p_w - sum_f W_wf p_f / sum_f W_wf] = s rho f . sum_f r_wf W_wf / sum_f W_wf (f: F_e along x and gravity),
  // and a wall particle with no fluid neighbour takes its edge particle's pressure. s scales
  // the rows like the Laplacian rows (their diagonal is about 4 pi W(0) / rho).
  const WallStencil* wall_stencil = nullptr;
  double body_force_x = 0, body_force_y = 0;
  double wall_row_scale = 1;
};

/// Builds rows  sum_b |A_ab| (p_a - p_b) = -(div u*)_a / dt  for every unknown a (A_ab with the
/// neighbour's volume V_b and eta_ab^2 = eta2_factor h_ab^2, sph/operators.hpp), where a dummy
/// b has p_b = p_owner(b) + dummy_offset[b] (or the interpolation of at_dummy_source between
/// its owner and partner, boundary/walls.hpp), the offsets moving to the
/// right-hand side; the reference particle's row is p = 0. Needs number_unknowns first and
/// column_of for every neighbour.
void assemble_pressure_system(const NeighbourList& list, const ParticleStore& particles,
                              const std::vector<double>& divergence,
                              const std::vector<double>& dummy_offset, double dt,
                              double density, double eta2_factor, std::int64_t reference_id,
                              PressureSystem& system, const PressureOptions& options = {});

struct SolveStats {
  int iterations = 0;          // both solves together
  int first_solve_iterations = 0;
  bool rebuilt = false;        // a new AMG hierarchy was built for this solve
  double relative_residual = 0;  // bound on |A p - b| / |b| of the returned pressure
  bool converged = false;
  double uniform_source = 0;  // the incompatible part of the source, spread uniformly
  double setup_seconds = 0, solve_seconds = 0, transfer_seconds = 0;
};

/// BiCGSTAB + BoomerAMG with the AMG hierarchy kept across steps. The particles move a
/// fraction of dr per step, so the operator changes slowly: a hierarchy built for an earlier
/// step's matrix still preconditions the present one (the Krylov method and the finest-level
/// smoother always use the present matrix, so only the iteration count depends on the reuse).
/// It is rebuilt every ppe.amg_reuse_steps steps, when the last solve needed more than
/// ppe.amg_rebuild_factor times the iterations of the solve right after the last rebuild, when
/// the number of unknowns changes, after invalidate(), and once more before giving up on a
/// solve that did not converge with a reused hierarchy.
class PressureSolver {
public:
  PressureSolver(MPI_Comm comm, const PpeParams& params);
  ~PressureSolver();
  PressureSolver(const PressureSolver&) = delete;
  PressureSolver& operator=(const PressureSolver&) = delete;

  /// Whether the next solve will build a new hierarchy (the caller renumbers rows then).
  bool rebuild_due(std::size_t unknowns) const;
  /// Drops the hierarchy and the cached uniform response: the next solve starts as a fresh
  /// solver does. Called after a rollback, and when an MPI run writes a restart file (one rank
  /// replays instead: Integrator::replay_start).
  void invalidate();
  /// Solves the system; `pressure` (one entry per unknown) is the initial guess on entry
  /// (warm start from the last step) and the solution on exit.
  SolveStats solve(const PressureSystem& system, std::vector<double>& pressure);
  /// Memory of the buffers handed to hypre (hypre's own matrices and hierarchy not included).
  std::size_t held_bytes() const {
    return isph::held_bytes(sizes_, diag_sizes_, offd_sizes_, row_ids_, columns_, guess_, ones_,
                            uniform_response_, reference_terms_);
  }

private:
  struct Hypre;  // hypre objects (matrices, vectors, solvers) kept between steps
  enum class Vector { rhs, solution };
  struct KrylovResult {
    int iterations = 0;
    double relative_residual = 0;
  };
  // The parts of solve(), in order.
  void load_system(const PressureSystem& system, const std::vector<double>& pressure);
  bool pressure_solve(bool rebuild, std::size_t unknowns, SolveStats& stats);
  void spread_incompatible_source(const PressureSystem& system, std::vector<double>& pressure,
                                  SolveStats& stats);
  void release_system();
  // Their tools.
  void build_hierarchy();
  void release_hierarchy();
  void share_reference_equation(const PressureSystem& system);
  void set_vector(Vector which, const std::vector<double>& values);
  void get_solution(std::vector<double>& values);
  void set_tolerance(double relative_residual);
  KrylovResult krylov_solve();

  MPI_Comm comm_;
  PpeParams params_;
  std::unique_ptr<Hypre> hypre_;
  std::size_t hierarchy_unknowns_ = 0;
  int steps_since_rebuild_ = 0;
  int iterations_after_rebuild_ = 0;
  int last_iterations_ = 0;
  std::vector<double> uniform_response_;  // response to a uniform unit source (warm start)
  // Buffers handed to hypre, kept between steps.
  std::vector<HYPRE_Int> sizes_, diag_sizes_, offd_sizes_;
  std::vector<HYPRE_BigInt> row_ids_, columns_;
  std::vector<double> reference_terms_;  // the reference equation, shared by every rank
  std::vector<double> guess_, ones_;
  double last_alpha_ = 0;                 // the last step's uniform source (0: none yet)
};

}  // namespace isph
