// Sorted cell list and neighbour lists (the Cabana-style three steps: bin, prefix-sum the
// offsets, permute). Cells are at least one kernel support wide, so a particle's neighbours lie
// in its own and the eight surrounding cells; x (and optionally y) wrap periodically.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "particles/resolution.hpp"
#include "util/memory.hpp"

namespace isph {

/// The computational box: periodic in x on [x_min, x_min + length_x); y periodic only if asked.
struct DomainBox {
  double x_min = 0, length_x = 1;
  double y_min = 0, length_y = 1;
  bool periodic_y = false;
  /// Minimum-image separation along x (and y when periodic).
  double wrap_dx(double dx) const {
    if (dx > 0.5 * length_x) return dx - length_x;
    if (dx < -0.5 * length_x) return dx + length_x;
    return dx;
  }
  double wrap_dy(double dy) const {
    if (!periodic_y) return dy;
    if (dy > 0.5 * length_y) return dy - length_y;
    if (dy < -0.5 * length_y) return dy + length_y;
    return dy;
  }
  /// Puts a coordinate back into the periodic range.
  double wrap_x(double x) const;
  double wrap_y(double y) const;
};

/// The smoothing length of the pair (a, b). Every pair operator evaluates W and grad W at
/// h_ab = (h_a + h_b) / 2, which keeps W_ab = W_ba and grad_a W_ab = -grad_b W_ba, so the
/// pair forces stay antisymmetric (momentum conserved) across a change of resolution; it is
/// the mean of Vacondio et al. (2013) and Sun et al. (2017). On a uniform set h_ab = h exactly.
inline double pair_smoothing_length(double h_a, double h_b) { return 0.5 * (h_a + h_b); }

class CellList {
public:
  /// `cell_size` must be at least the interaction radius.
  CellList(const DomainBox& box, double cell_size);
  /// Bins particles; afterwards `cell_start`/`cell_particles` list each cell's members.
  void bin(const std::vector<double>& x, const std::vector<double>& y);
  /// Order (new index -> old index) that makes particles contiguous by cell.
  std::vector<std::int32_t> sorted_order() const { return cell_particles_; }
  int cell_of(double x, double y) const;
  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }
  const std::vector<std::int32_t>& cell_start() const { return cell_start_; }
  const std::vector<std::int32_t>& cell_particles() const { return cell_particles_; }
  /// The (up to 9) distinct cells around cell (cx, cy), periodic wrap applied.
  int neighbour_cells(int cell, int out[9]) const;
  /// The same cells, in the same order, as stretches [begin, end) of `cell_particles`: cells
  /// next to each other in a row of cells are next to each other there, so a row of three is
  /// one stretch unless the periodic seam splits it.
  int neighbour_stretches(int cell, int begin[9], int end[9]) const;

  /// The cells within `rings` cells of `cell` (rings = 1: the 3 x 3 block) as stretches
  /// [begin, end) of `cell_particles`, one per row of cells, two where the periodic seam splits
  /// a row; `begin` and `end` hold max_ring_stretches entries. For particles of several sizes
  /// in cells one smallest support wide, a particle of larger support looks more rings out.
  int ring_stretches(int cell, int rings, int* begin, int* end) const;
  static constexpr int max_rings = 32;
  static constexpr int max_ring_stretches = 2 * (2 * max_rings + 1);
  /// Per cell, the largest of `value` (one entry per binned particle) over the cells within
  /// `rings` cells of it (0 where none holds a particle): how far a particle in that cell may
  /// have to look, on a set of several sizes.
  void largest_within_rings(const std::vector<double>& value, int rings, std::vector<double>& out) const;
  /// The narrower of the cell's two sides.
  double cell_width() const { return std::min(1.0 / inv_cell_x_, 1.0 / inv_cell_y_); }

private:
  DomainBox box_;
  int nx_ = 1, ny_ = 1;
  double inv_cell_x_ = 1, inv_cell_y_ = 1;
  std::vector<std::int32_t> cell_start_, cell_particles_;
  std::vector<std::int32_t> cell_of_particle_, fill_;  // scratch of bin()
};

/// Neighbour list in compressed rows, with the pair geometry each operator needs:
/// for the pair (a, b): r_ab = r_a - r_b (minimum image), r^2, and F_ab = (1/r) dW/dr so that
/// grad_a W_ab = r_ab F_ab.
struct NeighbourList {
  std::vector<std::int64_t> offset;  // row a: entries offset[a] .. offset[a+1]-1
  std::vector<std::int32_t> index;
  std::vector<double> dx, dy, r2, F;
  std::vector<double> W;                // kernel values, where a correction asks for them (else empty)
  std::vector<std::int32_t> row_count;  // scratch of the build, kept to avoid reallocation
  std::vector<double> nearby_h;         // scratch: per cell, the largest h within reach
  /// Pairs found by the second and later OpenMP threads, before they are copied into place
  /// (the first thread's rows come first and are written in place); kept between builds.
  struct PairBuffer {
    std::vector<std::int32_t> index;
    std::vector<double> dx, dy, r2;
  };
  std::vector<PairBuffer> thread_pairs;
  std::size_t rows() const { return offset.empty() ? 0 : offset.size() - 1; }
  std::size_t held_bytes() const {
    std::size_t bytes = isph::held_bytes(offset, index, dx, dy, r2, F, W, row_count, nearby_h);
    for (const PairBuffer& b : thread_pairs) bytes += isph::held_bytes(b.index, b.dx, b.dy, b.r2);
    return bytes;
  }
};

/// Finds all pairs (a, b) closer than the pair's support, support_over_h * (h_a + h_b) / 2
/// (excluding self), using a binned cell list whose cells are at least the smallest support
/// wide (particle a looks as many rings of cells out as its largest pair support needs; one
/// ring on a uniform set), for the first `rows` particles (all of them by default; a rank lists its owned
/// particles, whose neighbours may be ghosts). Leaves F zeroed; kernels fill it (sph/kernels.hpp).
void build_neighbour_list(const CellList& cells, const DomainBox& box, const std::vector<double>& x,
                          const std::vector<double>& y, const std::vector<double>& h,
                          double support_over_h, NeighbourList& list,
                          std::size_t rows = static_cast<std::size_t>(-1));

}  // namespace isph
