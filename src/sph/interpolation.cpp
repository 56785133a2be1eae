#include "sph/interpolation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sph/kernels.hpp"

namespace isph {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// A point is interpolated only where the fluid fills at least this share of its kernel support
// (about half at a plate, nothing inside the body or the walls).
constexpr double min_fluid_share = 0.25;

struct PointValue {
  double u = nan, v = nan, p = nan;
  bool valid = false;
};

// Kernel-weighted fit of f ~ a0 + a1 dx + a2 dy around the point (dx in units of the largest
// h, `kernel.h`, which also sets the cell size); with `shepard` only a0 (the normalised weighted
// mean). Returns a0 for u, v, p.
template <class K>
PointValue interpolate_point(const ScaledKernel<K>& kernel, Interpolation how, const CellList& cells,
                             const DomainBox& box, const ParticleStore& s, double X, double Y) {
  const double inv_h = 1.0 / kernel.h;
  double M[3][3] = {}, fu[3] = {}, fv[3] = {}, fp[3] = {};
  int around[9];
  const int m = cells.neighbour_cells(cells.cell_of(X, Y), around);
  const auto& start = cells.cell_start();
  const auto& members = cells.cell_particles();
  for (int c = 0; c < m; ++c)
    for (int j = start[around[c]]; j < start[around[c] + 1]; ++j) {
      const std::int32_t b = members[j];
      if (s.kind[b] != Kind::fluid) continue;
      const double dx = box.wrap_dx(s.x[b] - X), dy = box.wrap_dy(s.y[b] - Y);
      const double r2 = dx * dx + dy * dy;
      const ScaledKernel<K> own{s.h[b]};
      if (r2 >= own.radius() * own.radius()) continue;
      const double w = own.W(std::sqrt(r2)) * s.volume[b];
      const double basis[3] = {1.0, dx * inv_h, dy * inv_h};
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) M[i][k] += w * basis[i] * basis[k];
        fu[i] += w * basis[i] * s.u[b];
        fv[i] += w * basis[i] * s.v[b];
        fp[i] += w * basis[i] * s.p[b];
      }
    }
  PointValue out;
  const double share = M[0][0];
  if (share < min_fluid_share) return out;
  out.valid = true;
  out.u = fu[0] / share;
  out.v = fv[0] / share;
  out.p = fp[0] / share;
  if (how == Interpolation::shepard) return out;
  // Cramer's rule for a0 of M a = f. The determinant over share^3 measures how well the
  // neighbourhood spans a plane; next to a wall a one-sided fit is kept only if well posed.
  auto det3 = [](const double A[3][3]) {
    return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
           A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  };
  const double det = det3(M);
  if (!(det > 1e-4 * share * share * share)) return out;
  auto first_unknown = [&](const double f[3]) {
    double A[3][3];
    for (int i = 0; i < 3; ++i) {
      A[i][0] = f[i];
      A[i][1] = M[i][1];
      A[i][2] = M[i][2];
    }
    return det3(A) / det;
  };
  out.u = first_unknown(fu);
  out.v = first_unknown(fv);
  out.p = first_unknown(fp);
  return out;
}
}  // namespace

PointValues interpolate_fluid(const ParticleStore& source, const DomainBox& box, KernelType kernel_type,
                              Interpolation how, const std::vector<double>& X,
                              const std::vector<double>& Y) {
  if (X.size() != Y.size()) throw std::invalid_argument("interpolate_fluid: X and Y differ in length");
  const std::size_t n = X.size();
  PointValues out;
  out.u.assign(n, nan);
  out.v.assign(n, nan);
  out.p.assign(n, nan);
  out.valid.assign(n, 0);
  double h_max = 0;
  for (std::size_t b = 0; b < source.size(); ++b) h_max = std::max(h_max, source.h[b]);
  Kernel(kernel_type).visit(h_max, [&](auto kernel) {
    CellList cells(box, kernel.radius());
    cells.bin(source.x, source.y);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < n; ++k) {
      const PointValue value = interpolate_point(kernel, how, cells, box, source, X[k], Y[k]);
      if (!value.valid) continue;
      out.u[k] = value.u;
      out.v[k] = value.v;
      out.p[k] = value.p;
      out.valid[k] = 1;
    }
  });
  return out;
}

}  // namespace isph
