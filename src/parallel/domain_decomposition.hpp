// Domain decomposition over MPI ranks: slabs along the periodic channel (x). Each rank owns the
// particles of its slab and stores them first, [0, owned); copies of other ranks' particles
// within one kernel support of its own ("ghosts") follow, refreshed every step. Every loop of
// the step runs over owned rows only and reads ghosts as neighbours, so a rank computes
// exactly what the one-rank run computes for the same particles.
//
// - Fluid particles belong to the slab holding their x. Wall particles never move; an edge
//   particle belongs to the slab holding it, a dummy to its edge particle's rank, so the
//   dummy's pressure rule (boundary/walls.hpp) and its PPE column stay local. A ghost dummy is
//   always sent with its edge particle, and with its second, interpolation edge particle
//   (scheme.dummy_pressure_point = 'foot_point'), which the cuts keep on the same rank.
// - Migration (fluid that has drifted into another slab goes to that slab's rank) happens only
//   when the caller asks, i.e. when the PPE rows are renumbered and a new AMG hierarchy is
//   built, because the hypre row partition must not change under a reused hierarchy. Between
//   migrations particles drift a few tenths of dr past their slab; ghosts are chosen against
//   each rank's actual extent, so the drift costs a few more ghosts, never a missing neighbour.
// - Slab cuts split the initial particles into equal counts, so the body's slab is not heavier;
//   a cut between two edge particles that a dummy interpolates between moves behind the body.
//   Splits and merges (refinement/split_merge.hpp) and the flow change the counts, and a
//   particle's cost is its neighbour pairs, which differ at zone faces: rebalance() re-cuts
//   the slabs into equal shares of the pairs (measured by the caller on the last neighbour
//   list) and hands every particle, walls too, to its new slab's rank. The integrator calls it
//   at an AMG rebuild step when the largest rank's pairs exceed run.rebalance_threshold times
//   the mean.
// - With one rank every call is a no-op or a copy: the serial run is unchanged bit for bit.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <optional>
#include <vector>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

namespace isph {

/// Cuts [0, length) into `ranks` slabs of equal cost, where cost[k] is the cost of bin k (bins
/// length / cost.size() wide, linear within a bin): cuts[0] = 0, ..., cuts[ranks] = length. An
/// inner cut in (tied_lo, tied_hi] moves just past tied_hi (the edge particles a dummy
/// interpolates between stay on one rank). Empty when a slab would be narrower than min_width.
std::vector<double> cost_balanced_cuts(const std::vector<double>& cost, double length, int ranks, double tied_lo,
                                       double tied_hi, double min_width);

class DomainDecomposition {
public:
  /// Cuts the channel into one slab per rank of `comm` from the initial (global) particles.
  /// `halo_width` is the interaction radius.
  DomainDecomposition(MPI_Comm comm, const DomainBox& box, double halo_width,
                      const ParticleStore& global);

  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  bool distributed() const { return ranks_ > 1; }
  MPI_Comm comm() const { return comm_; }
  /// Particles owned by this rank (the first `owned()` entries of the store).
  std::size_t owned() const { return owned_; }
  /// The slab [x_first, x_last) of `rank` (x_min + cut).
  std::pair<double, double> slab(int rank) const;

  /// Reduces a global store (as built or read from a restart file) to this rank's particles.
  void keep_owned(ParticleStore& s);
  /// Declares `s` (no ghosts) to be exactly this rank's particles, e.g. after a rollback.
  void adopt(const ParticleStore& s) { owned_ = s.size(); }
  /// Drops the ghosts, leaving the owned particles.
  void drop_ghosts(ParticleStore& s) const;
  /// Hands owned fluid particles outside this rank's slab to the slab's rank (no ghosts present).
  void migrate(ParticleStore& s);
  /// The largest rank's `local_cost` over the mean over ranks (1 with one rank).
  double imbalance(double local_cost) const;
  /// Re-cuts the slabs into equal shares of `cost` (one entry per owned particle, no ghosts
  /// present; a dummy's cost counts at its edge particle's x) and hands every particle whose
  /// slab changed, walls included, to its new rank. Returns false, cuts unchanged, when the
  /// balanced slabs would be narrower than two kernel supports.
  bool rebalance(ParticleStore& s, const std::vector<double>& cost);
  /// Appends ghosts: every particle of another rank within `halo_width` of this rank's extent,
  /// and the edge particle(s) of every ghost dummy. `column` (one entry per owned particle: its
  /// global PPE column, -1 for a dummy) is extended with the ghosts' columns.
  void exchange_ghosts(ParticleStore& s, std::vector<std::int32_t>& column);
  /// Refreshes the ghost entries of per-particle fields from their owners (same ghosts as the
  /// last exchange_ghosts); each field must have room for owned + ghosts.
  void update_ghosts(std::initializer_list<std::vector<double>*> fields);
  /// Every rank's owned particles in id order on rank 0 (others get an empty store). With one
  /// rank, returns `s` as stored (no copy).
  const ParticleStore& gather(const ParticleStore& s);

  // Reductions over ranks (identical results on every rank).
  double sum(double value) const;
  void sum(double* values, int count) const;
  std::int64_t sum(std::int64_t value) const;
  /// The sum of `value` over the ranks below this one (0 on rank 0).
  std::int64_t exclusive_sum(std::int64_t value) const;
  double max(double value) const;
  /// Every rank's `values`, concatenated in rank order, on every rank.
  std::vector<std::int64_t> all_gather(const std::vector<std::int64_t>& values) const;
  double min(double value) const;
  bool any(bool value) const;
  /// The message of the lowest rank that has one, on every rank.
  std::optional<std::string> first_message(const std::optional<std::string>& message) const;

private:
  int slab_of(double x) const;
  int home_rank(const ParticleStore& s, std::size_t a) const;
  // Sends every owned particle (fluid only unless walls_too) whose home rank is another to it.
  void hand_over(ParticleStore& s, bool walls_too);
  void exchange(const std::vector<std::vector<double>>& send, std::vector<double>& received,
                int record);

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  DomainBox box_;
  double halo_width_;
  std::vector<double> cuts_;  // slab r is [x_min + cuts_[r], x_min + cuts_[r + 1])
  double tied_lo_ = 0, tied_hi_ = -1;  // the range (from x_min) no cut may fall in
  std::size_t owned_ = 0;
  std::vector<std::vector<std::int32_t>> send_index_;  // ghosts sent to each rank (owned indices)
  // Buffers kept between steps.
  std::vector<std::vector<double>> send_buffer_;
  std::vector<double> recv_buffer_, send_flat_, extents_;
  std::vector<int> counts_[4];  // send / receive counts and displacements of exchange()
  std::vector<std::int32_t> stamp_;
  ParticleStore gathered_;
};

}  // namespace isph
