#include "particles/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include <omp.h>

namespace isph {

double DomainBox::wrap_x(double x) const {
  double t = std::fmod(x - x_min, length_x);
  if (t < 0) t += length_x;
  if (t >= length_x) t -= length_x;
  return x_min + t;
}

double DomainBox::wrap_y(double y) const {
  if (!periodic_y) return y;
  double t = std::fmod(y - y_min, length_y);
  if (t < 0) t += length_y;
  if (t >= length_y) t -= length_y;
  return y_min + t;
}

CellList::CellList(const DomainBox& box, double cell_size) : box_(box) {
  nx_ = std::max(1, static_cast<int>(std::floor(box.length_x / cell_size)));
  ny_ = std::max(1, static_cast<int>(std::floor(box.length_y / cell_size)));
  // Periodic wrap with fewer than three cells would visit a cell twice.
  if (nx_ < 3 || (box.periodic_y && ny_ < 3))
    throw std::invalid_argument("periodic box must span at least three interaction radii");
  inv_cell_x_ = nx_ / box.length_x;
  inv_cell_y_ = ny_ / box.length_y;
}

int CellList::cell_of(double x, double y) const {
  int cx = static_cast<int>(std::floor((x - box_.x_min) * inv_cell_x_));
  int cy = static_cast<int>(std::floor((y - box_.y_min) * inv_cell_y_));
  cx = std::clamp(cx, 0, nx_ - 1);
  cy = std::clamp(cy, 0, ny_ - 1);
  return cy * nx_ + cx;
}

void CellList::bin(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  const int ncell = nx_ * ny_;
  std::vector<std::int32_t>& cell = cell_of_particle_;
  cell.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) cell[i] = cell_of(x[i], y[i]);
  cell_start_.assign(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[cell[i] + 1];
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  cell_particles_.resize(n);
  std::vector<std::int32_t>& fill = fill_;
  fill.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_particles_[fill[cell[i]]++] = static_cast<std::int32_t>(i);
}

int CellList::neighbour_cells(int c, int out[9]) const {
  const int cx = c % nx_, cy = c / nx_;
  int count = 0;
  for (int oy = -1; oy <= 1; ++oy) {
    int y = cy + oy;
    if (box_.periodic_y) {
      y = (y + ny_) % ny_;
    } else if (y < 0 || y >= ny_) {
      continue;
    }
    for (int ox = -1; ox <= 1; ++ox) {
      const int x = (cx + ox + nx_) % nx_;
      out[count++] = y * nx_ + x;
    }
  }
  return count;
}

int CellList::neighbour_stretches(int c, int begin[9], int end[9]) const {
  int cell[9];
  const int m = neighbour_cells(c, cell);
  int count = 0;
  for (int k = 0; k < m; ++k) {
    if (count > 0 && cell[k] == cell[k - 1] + 1 && cell[k] / nx_ == cell[k - 1] / nx_) {
      end[count - 1] = cell_start_[cell[k] + 1];
      continue;
    }
    begin[count] = cell_start_[cell[k]];
    end[count++] = cell_start_[cell[k] + 1];
  }
  return count;
}

int CellList::ring_stretches(int c, int rings, int* begin, int* end) const {
  if (rings > max_rings) throw std::logic_error("ring_stretches: more rings than max_rings");
  const int cx = c % nx_, cy = c / nx_;
  int count = 0;
  auto add = [&](int row, int x_first, int x_last) {  // cells x_first..x_last of one row
    begin[count] = cell_start_[row * nx_ + x_first];
    end[count++] = cell_start_[row * nx_ + x_last + 1];
  };
  for (int oy = -rings; oy <= rings; ++oy) {
    int y = cy + oy;
    if (box_.periodic_y) {
      if (2 * rings + 1 > ny_) throw std::logic_error("ring_stretches: rings wrap the periodic y");
      y = (y + ny_) % ny_;
    } else if (y < 0 || y >= ny_) {
      continue;
    }
    const int x0 = cx - rings, x1 = cx + rings;
    if (2 * rings + 1 >= nx_) {
      add(y, 0, nx_ - 1);
    } else if (x0 < 0) {
      add(y, x0 + nx_, nx_ - 1);
      add(y, 0, x1);
    } else if (x1 >= nx_) {
      add(y, x0, nx_ - 1);
      add(y, 0, x1 - nx_);
    } else {
      add(y, x0, x1);
    }
  }
  return count;
}

void CellList::largest_within_rings(const std::vector<double>& value, int rings, std::vector<double>& out) const {
  const int ncell = nx_ * ny_;
  std::vector<double> own(ncell, 0.0), along_x(ncell, 0.0);
#pragma omp parallel for schedule(static)
  for (int c = 0; c < ncell; ++c)
    for (std::int32_t j = cell_start_[c]; j < cell_start_[c + 1]; ++j)
      own[c] = std::max(own[c], value[cell_particles_[j]]);
  // A square block's maximum, separably: along x (periodic), then along y.
  const int rx = std::min(rings, (nx_ - 1) / 2), ry = std::min(rings, (ny_ - 1) / 2);
#pragma omp parallel for schedule(static)
  for (int cy = 0; cy < ny_; ++cy)
    for (int cx = 0; cx < nx_; ++cx) {
      double m = 0;
      for (int o = -rx; o <= rx; ++o) m = std::max(m, own[cy * nx_ + (cx + o + nx_) % nx_]);
      along_x[cy * nx_ + cx] = m;
    }
  out.assign(ncell, 0.0);
#pragma omp parallel for schedule(static)
  for (int cy = 0; cy < ny_; ++cy)
    for (int cx = 0; cx < nx_; ++cx) {
      double m = 0;
      for (int o = -ry; o <= ry; ++o) {
        int y = cy + o;
        if (box_.periodic_y) y = (y + ny_) % ny_;
        else if (y < 0 || y >= ny_) continue;
        m = std::max(m, along_x[y * nx_ + cx]);
      }
      out[cy * nx_ + cx] = m;
    }
}

namespace {
// The four per-pair arrays a build writes, grown in steps of 1/16 as rows are appended.
struct PairArrays {
  std::vector<std::int32_t>& index;
  std::vector<double>&dx, &dy, &r2;
  void make_room(std::size_t needed) {
    if (needed <= index.size()) return;
    const std::size_t size = needed + needed / 16;
    index.resize(size);
    dx.resize(size);
    dy.resize(size);
    r2.resize(size);
  }
  void resize(std::size_t size) {
    resize_with_headroom(index, size);
    resize_with_headroom(dx, size);
    resize_with_headroom(dy, size);
    resize_with_headroom(r2, size);
  }
};

// The pairs of rows first .. last-1 appended to `out` (row counts to `count`); returns the
// number of pairs. A function template of its own (not a lambda), so that the compiler keeps
// the arrays in registers in the candidate loop.
template <class H>
std::size_t collect_row_pairs(const CellList& cells, const DomainBox& box, const double* x,
                              const double* y, H h, double support_over_h, const double* nearby_h,
                              std::size_t first, std::size_t last, std::int32_t* count, PairArrays& out) {
  const std::int32_t* members = cells.cell_particles().data();
  // (support x h_ab)^2, one number on a uniform set.
  double uniform_radius2 = 0;
  if constexpr (std::is_same_v<H, UniformValue>)
    uniform_radius2 = (support_over_h * h[0]) * (support_over_h * h[0]);
  auto pair_radius2 = [&](std::size_t a, std::int32_t b) {
    if constexpr (std::is_same_v<H, UniformValue>) {
      return uniform_radius2;
    } else {
      const double radius = support_over_h * pair_smoothing_length(h[a], h[b]);
      return radius * radius;
    }
  };
  // Per-particle sizes: the rings of cells each row needs for its largest pair support.
  const double inv_cell = 1.0 / cells.cell_width();
  int uniform_rings = 1;
  if constexpr (std::is_same_v<H, UniformValue>) uniform_rings = std::max(1, static_cast<int>(std::ceil(support_over_h * h[0] * inv_cell - 1e-12)));
  std::size_t k = 0;
  for (std::size_t a = first; a < last; ++a) {
    int begin[CellList::max_ring_stretches], end[CellList::max_ring_stretches];
    int m = 0;
    if constexpr (std::is_same_v<H, UniformValue>) {
      // One ring when the cells are one support wide; more on a rank whose particles are all
      // coarser than the run's smallest (cells are sized for that).
      if (uniform_rings == 1) m = cells.neighbour_stretches(cells.cell_of(x[a], y[a]), begin, end);
      else m = cells.ring_stretches(cells.cell_of(x[a], y[a]), uniform_rings, begin, end);
    } else {
      // The largest h near a's cell, not the run's: inside a fine zone a fine particle then
      // walks the 3 x 3 block, not the rings a coarse neighbour would need.
      const int c = cells.cell_of(x[a], y[a]);
      const double reach = support_over_h * pair_smoothing_length(h[a], std::max(h[a], nearby_h[c]));
      const int rings = std::max(1, static_cast<int>(std::ceil(reach * inv_cell - 1e-12)));
      m = cells.ring_stretches(c, rings, begin, end);
    }
    std::size_t candidates = 0;
    for (int s = 0; s < m; ++s) candidates += end[s] - begin[s];
    out.make_room(k + candidates);
    const std::size_t row_start = k;
    for (int s = 0; s < m; ++s) {
      for (int j = begin[s]; j < end[s]; ++j) {
        const std::int32_t b = members[j];
        if (static_cast<std::size_t>(b) == a) continue;
        const double dx = box.wrap_dx(x[a] - x[b]);
        const double dy = box.wrap_dy(y[a] - y[b]);
        const double r2 = dx * dx + dy * dy;
        if (r2 < pair_radius2(a, b)) {
          out.index[k] = b;
          out.dx[k] = dx;
          out.dy[k] = dy;
          out.r2[k] = r2;
          ++k;
        }
      }
    }
    count[a] = static_cast<std::int32_t>(k - row_start);
  }
  return k;
}
}  // namespace

void build_neighbour_list(const CellList& cells, const DomainBox& box, const std::vector<double>& x,
                          const std::vector<double>& y, const std::vector<double>& h,
                          double support_over_h, NeighbourList& list, std::size_t rows) {
  const std::size_t n = std::min(rows, x.size());
  // On a set of several sizes, the largest h within the reach of the largest pair support of
  // each cell (any neighbour b of a lies there, so a's reach with it bounds every pair of a).
  std::vector<double>& nearby_h = list.nearby_h;
  visit_values(h, [&](auto h_of) {
    if constexpr (!std::is_same_v<decltype(h_of), UniformValue>) {
      const double widest = support_over_h * h_of.largest;
      cells.largest_within_rings(h, static_cast<int>(std::ceil(widest / cells.cell_width() - 1e-12)), nearby_h);
    }
  });
  std::vector<std::int32_t>& count = list.row_count;
  count.resize(n);
  list.offset.resize(n + 1);
  // One pass over the candidates: each thread takes a contiguous block of rows in order and
  // appends its pairs (the first thread's straight into the list, whose rows it starts), then
  // the offsets are summed and the other threads copy their pairs in behind. Every row is
  // written by one thread only, in the cell order of neighbour_cells, so the list is the same
  // for any number of threads.
#pragma omp parallel
  {
    const int threads = omp_get_num_threads(), thread = omp_get_thread_num();
#pragma omp single
    list.thread_pairs.resize(threads);
    NeighbourList::PairBuffer& buffer = list.thread_pairs[thread];
    PairArrays out = thread == 0 ? PairArrays{list.index, list.dx, list.dy, list.r2}
                                 : PairArrays{buffer.index, buffer.dx, buffer.dy, buffer.r2};
    const std::size_t first = n * thread / threads, last = n * (thread + 1) / threads;
    std::size_t k = 0;
    visit_values(h, [&](auto h_of) {
      k = collect_row_pairs(cells, box, x.data(), y.data(), h_of, support_over_h, nearby_h.data(),
                            first, last, count.data(), out);
    });
#pragma omp barrier
#pragma omp single
    {
      list.offset[0] = 0;
      for (std::size_t a = 0; a < n; ++a) list.offset[a + 1] = list.offset[a] + count[a];
      PairArrays{list.index, list.dx, list.dy, list.r2}.resize(list.offset[n]);
      resize_with_headroom(list.F, list.offset[n]);
    }
    if (thread > 0 && k > 0) {
      const std::int64_t at = list.offset[first];
      std::copy_n(buffer.index.begin(), k, list.index.begin() + at);
      std::copy_n(buffer.dx.begin(), k, list.dx.begin() + at);
      std::copy_n(buffer.dy.begin(), k, list.dy.begin() + at);
      std::copy_n(buffer.r2.begin(), k, list.r2.begin() + at);
    }
  }
  std::fill(list.F.begin(), list.F.end(), 0.0);
}

}  // namespace isph
