// Particle-distribution quality and divergence error, the stability diagnostics of a long run
// (run/stress, doc/stability.md): logged every output.quality_interval steps to quality.csv.
//   kernel sum  C_a = V_a W_aa + sum_b V_b W_ab over fluid particles (1 on a perfect lattice; its
//               spread grows as the distribution clusters or opens up; walls count, since the
//               dummy layers complete the support),
//   spacing     the smallest distance of a fluid particle to any neighbour, over dr (a graded
//               run also logs where that pair is, its ids and levels: ids from the start count
//               up are made by splits, and a merge keeps its group's smallest id),
//   divergence  |div u| of the corrected velocity (Eq. 11), times h / U0 (h of the finest level).
// A graded run also logs them per level and over the interface rows (fluid particles with a
// fluid neighbour of another level), where splits, merges and the change of h meet.
#pragma once
#include <cmath>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

namespace isph {

/// Partial sums over one rank's rows; combine ranks with sums, minima and maxima.
struct QualityTotals {
  double fluid = 0;                   // number of fluid particles
  double kernel_sum = 0, kernel_sum2 = 0;
  double kernel_sum_min = 1e300, kernel_sum_max = -1e300;
  double min_spacing2 = 1e300;        // [length^2]
  std::int32_t closest_a = -1, closest_b = -1;  // the rows of that pair (row a fluid)
  double divergence2 = 0, divergence_max = 0;  // [1/time^2], [1/time]
};

/// The totals of all fluid rows, and of a graded run's levels and interface rows (fluid
/// particles with a neighbour of another level).
struct QualityByLevel {
  QualityTotals all;
  std::vector<QualityTotals> level;  // one per level (empty for a uniform run)
  QualityTotals interface;
};

inline void add_row(QualityTotals& q, double c, double d) {
  q.fluid += 1;
  q.kernel_sum += c;
  q.kernel_sum2 += c * c;
  if (c < q.kernel_sum_min) q.kernel_sum_min = c;
  if (c > q.kernel_sum_max) q.kernel_sum_max = c;
  q.divergence2 += d * d;
  if (std::fabs(d) > q.divergence_max) q.divergence_max = std::fabs(d);
}

/// Totals over the fluid rows of `list`; `kernel_w(r, h)` = W(r, h), taken at h_ab; `levels`
/// the number of levels of a graded run (0: uniform, no per-level totals).
template <class KernelW>
QualityByLevel measure_quality(const NeighbourList& list, const ParticleStore& s,
                               const std::vector<double>& divergence, KernelW&& kernel_w, int levels = 0) {
  QualityByLevel q;
  q.level.resize(levels);
  const std::size_t n = list.rows();
  for (std::size_t a = 0; a < n; ++a) {
    if (s.kind[a] != Kind::fluid) continue;
    double c = s.volume[a] * kernel_w(0.0, s.h[a]);
    bool interface = false;
    for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
      const std::int32_t b = list.index[k];
      c += s.volume[b] * kernel_w(std::sqrt(list.r2[k]), pair_smoothing_length(s.h[a], s.h[b]));
      if (list.r2[k] < q.all.min_spacing2) {
        q.all.min_spacing2 = list.r2[k];
        q.all.closest_a = static_cast<std::int32_t>(a);
        q.all.closest_b = b;
      }
      interface = interface || (s.kind[b] == Kind::fluid && s.level[b] != s.level[a]);
    }
    add_row(q.all, c, divergence[a]);
    if (levels == 0) continue;
    add_row(q.level[std::min<int>(s.level[a], levels - 1)], c, divergence[a]);
    if (interface) add_row(q.interface, c, divergence[a]);
  }
  return q;
}

}  // namespace isph
