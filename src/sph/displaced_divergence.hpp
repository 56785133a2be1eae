// The PPE source div u* (Eq. 11) on displaced particle positions (scheme.divergence_positions).
//
// Why: Eq. 7 makes u^{n+1} divergence-free on the positions r^n, but u^{n+1} then carries the
// particles from r^n to r^{n+1} (Eq. 9): the constraint is met half a step to a step before the
// velocity is used. The next step's source, div u^{n+1} on r^{n+1}, then holds the change of
// the discrete divergence over the move, [D(r^{n+1}) - D(r^n)] u^{n+1} / dt, which is what
// carries the convective part of the pressure, lagged by that much: an error of first order in
// dt in the near-body pressure (doc/accuracy_studies.md, "Time step against error"). Taking the source on
// r^n + s u* (s = dt / 2: centred on the step's pressure in the leapfrog reading of Eq. 9;
// s = dt: where the step's velocity takes the particles, up to O(dt^2)) moves that lag; walls
// (u* = 0) stay where they are. As dt -> 0 every choice is Eq. 11.
#pragma once
#include <cmath>
#include <vector>

#include "particles/cell_list.hpp"
#include "sph/gradient_correction.hpp"
#include "sph/kernels.hpp"

namespace isph {

/// Eq. 11 of the field (fu, fv) for every row of `list` (V_b, h_ab per pair) with the pair vectors
/// r_ab + shift (u_a - u_b) in place of r_ab (`shift` is a time, (u, v) the velocity that moves
/// the particles) and the kernel gradient of those vectors. With a `correction`, the corrected
/// form with the matrices (and, for 'zero_sum', gamma) of the displaced positions, so that the
/// divergence stays exact for linear fields there. Pairs that would enter the support during
/// the shift are not in the list; they would enter at the kernel's edge, where grad W vanishes
/// to fourth order (quintic).
template <class K>
void displaced_velocity_divergence(const ScaledKernel<K>&, const NeighbourList& list,
                                   const std::vector<double>& u, const std::vector<double>& v,
                                   const std::vector<double>& fu, const std::vector<double>& fv,
                                   double shift, const std::vector<double>& volume_field,
                                   const std::vector<double>& h_field, Correction correction,
                                   std::vector<double>& div) {
  const std::size_t n = list.rows();
  div.resize(n);
  const bool zero_sum = correction == Correction::zero_sum;
  visit_resolution(h_field, volume_field, [&](auto h, auto volume) {
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      MomentSums m;
      double gxx = 0, gxy = 0, gyx = 0, gyy = 0, wu = 0, wv = 0;
      for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
        const std::int32_t b = list.index[k];
        const double dx = list.dx[k] + shift * (u[a] - u[b]), dy = list.dy[k] + shift * (v[a] - v[b]);
        const double du = fu[a] - fu[b], dv = fv[a] - fv[b];
        const ScaledKernel<K> kernel{pair_smoothing_length(h[a], h[b])};
        const double r = std::sqrt(dx * dx + dy * dy), F = volume[b] * kernel.F(r);
        m.add_gradient(F, dx, dy);
        gxx += du * F * dx;
        gxy += du * F * dy;
        gyx += dv * F * dx;
        gyy += dv * F * dy;
        if (zero_sum) {
          const double VW = volume[b] * kernel.W(r);
          m.add_value(F, VW, dx, dy);
          wu += du * VW;
          wv += dv * VW;
        }
      }
      double lxx, lxy, lyx, lyy, gamma_x, gamma_y;
      switch (correction) {
        case Correction::none: div[a] = -(gxx + gyy); break;
        case Correction::renormalised:
          m.renormalised(lxx, lxy, lyx, lyy);
          div[a] = -(lxx * gxx + lxy * (gxy + gyx) + lyy * gyy);
          break;
        case Correction::zero_sum:
          m.zero_sum(lxx, lxy, lyx, lyy, gamma_x, gamma_y);
          div[a] = -(lxx * (gxx - gamma_x * wu) + lxy * (gxy - gamma_y * wu) + lyx * (gyx - gamma_x * wv) +
                     lyy * (gyy - gamma_y * wv));
          break;
      }
    }
  });
}

}  // namespace isph
