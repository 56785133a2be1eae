// Particle-distribution quality and divergence error, the stability diagnostics of a long run
// (run/stress, doc/stability.md): logged every output.quality_interval steps to quality.csv.
//   kernel sum  C_a = V_a W_aa + sum_b V_b W_ab over fluid particles (1 on a perfect lattice; its
//               spread grows as the distribution clusters or opens up; walls count, since the
//               dummy layers complete the support),
//   spacing     the smallest distance of a fluid particle to any neighbour, over dr,
//   divergence  |div u| of the corrected velocity (Eq. 11), times h / U0.
#pragma once
#include <cmath>
#include <cstddef>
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
  double divergence2 = 0, divergence_max = 0;  // [1/time^2], [1/time]
};

/// Totals over the fluid rows of `list`; `kernel_w(r, h)` = W(r, h), taken at h_ab.
template <class KernelW>
QualityTotals measure_quality(const NeighbourList& list, const ParticleStore& s,
                              const std::vector<double>& divergence, KernelW&& kernel_w) {
  QualityTotals q;
  const std::size_t n = list.rows();
  for (std::size_t a = 0; a < n; ++a) {
    if (s.kind[a] != Kind::fluid) continue;
    double c = s.volume[a] * kernel_w(0.0, s.h[a]);
    for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
      const std::int32_t b = list.index[k];
      c += s.volume[b] * kernel_w(std::sqrt(list.r2[k]), pair_smoothing_length(s.h[a], s.h[b]));
      if (list.r2[k] < q.min_spacing2) q.min_spacing2 = list.r2[k];
    }
    q.fluid += 1;
    q.kernel_sum += c;
    q.kernel_sum2 += c * c;
    if (c < q.kernel_sum_min) q.kernel_sum_min = c;
    if (c > q.kernel_sum_max) q.kernel_sum_max = c;
    const double d = divergence[a];
    q.divergence2 += d * d;
    if (std::fabs(d) > q.divergence_max) q.divergence_max = std::fabs(d);
  }
  return q;
}

}  // namespace isph
