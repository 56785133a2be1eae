#include "particles/cell_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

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

void build_neighbour_list(const CellList& cells, const DomainBox& box, const std::vector<double>& x,
                          const std::vector<double>& y, double radius, NeighbourList& list,
                          std::size_t rows) {
  const std::size_t n = std::min(rows, x.size());
  const double radius2 = radius * radius;
  const auto& start = cells.cell_start();
  const auto& members = cells.cell_particles();
  std::vector<std::int32_t>& count = list.row_count;
  count.resize(n);
  // Two passes (count, then fill) so every particle writes only its own row.
  auto visit = [&](std::size_t a, auto&& on_pair) {
    int around[9];
    const int m = cells.neighbour_cells(cells.cell_of(x[a], y[a]), around);
    for (int k = 0; k < m; ++k) {
      for (int j = start[around[k]]; j < start[around[k] + 1]; ++j) {
        const std::int32_t b = members[j];
        if (static_cast<std::size_t>(b) == a) continue;
        const double dx = box.wrap_dx(x[a] - x[b]);
        const double dy = box.wrap_dy(y[a] - y[b]);
        const double r2 = dx * dx + dy * dy;
        if (r2 < radius2) on_pair(b, dx, dy, r2);
      }
    }
  };
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    std::int32_t c = 0;
    visit(a, [&](std::int32_t, double, double, double) { ++c; });
    count[a] = c;
  }
  list.offset.resize(n + 1);
  list.offset[0] = 0;
  for (std::size_t a = 0; a < n; ++a) list.offset[a + 1] = list.offset[a] + count[a];
  const std::size_t pairs = list.offset[n];
  resize_with_headroom(list.index, pairs);
  resize_with_headroom(list.dx, pairs);
  resize_with_headroom(list.dy, pairs);
  resize_with_headroom(list.r2, pairs);
  resize_with_headroom(list.F, pairs);
  std::fill(list.F.begin(), list.F.end(), 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    std::int64_t k = list.offset[a];
    visit(a, [&](std::int32_t b, double dx, double dy, double r2) {
      list.index[k] = b;
      list.dx[k] = dx;
      list.dy[k] = dy;
      list.r2[k] = r2;
      ++k;
    });
  }
}

}  // namespace isph
