#include "diagnostics/forces.hpp"

namespace isph {

WallForce wall_force(const NeighbourList& list, const ParticleStore& s, Wall wall,
                     const ViscousTerm& viscous, double density, double level,
                     const std::vector<double>& u, const std::vector<double>& v) {
  WallForce f;
  // Few particles belong to walls: a serial loop in particle order is cheap and deterministic.
  for (std::size_t b = 0; b < list.rows(); ++b) {
    if (s.wall[b] != wall) continue;
    for (std::int64_t k = list.offset[b]; k < list.offset[b + 1]; ++k) {
      const std::int32_t a = list.index[k];
      if (s.kind[a] != Kind::fluid) continue;
      const double r_ab_x = -list.dx[k], r_ab_y = -list.dy[k];  // list holds r_b - r_a here
      const double pair_scale = s.mass[a] * s.volume[b] / density;
      const double w = pair_scale * (s.p[a] + s.p[b] - 2 * level) * list.F[k];
      f.pressure_x += w * r_ab_x;
      f.pressure_y += w * r_ab_y;
      double ax = 0, ay = 0;
      viscous.pair(u[a] - u[b], v[a] - v[b], r_ab_x, r_ab_y, list.r2[k], list.F[k], s.volume[b],
                   pair_smoothing_length(s.h[a], s.h[b]), ax, ay);
      f.viscous_x -= s.mass[a] * ax;
      f.viscous_y -= s.mass[a] * ay;
    }
  }
  return f;
}

PressureTotal edge_pressure_total(const ParticleStore& s, Wall wall, std::size_t count) {
  PressureTotal total;
  for (std::size_t a = 0; a < count; ++a) {
    if (s.wall[a] == wall && s.kind[a] == Kind::edge) {
      total.sum += s.p[a];
      total.count += 1;
    }
  }
  return total;
}

}  // namespace isph
