// Force of the fluid on the body by the integral over its true surface,
//   F = - oint p n ds + oint mu du/dn ds,
// n the outward normal (into the fluid): a second measure beside the pair sum of forces.hpp,
// one that does not go through the wall particles' interactions. At a no-slip wall the viscous
// traction tau . n is mu du/dn (the tangential derivatives of u vanish on the wall, and with
// them d(u . n)/dn by continuity).
//   - Pressure: the body's edge particles' own PPE pressures on the polygon through them, by
//     the trapezoidal rule (each edge particle weighs half the chord between its two polygon
//     neighbours, turned outwards). The polygon's n ds sum to zero, so the result is free of the
//     pressure level, and it is exact for a pressure linear on the polygon, whose area is the
//     body's (square, edge particles on the surface) or the inscribed polygon's (circle).
//   - Viscous: du/dn at quadrature points on the true surface (points_per_quarter per side of
//     the square, 4 x that round the circle, midpoint rule) by a kernel-weighted least-squares
//     fit u = g d + c d^2 + e d s to the fluid particles within one kernel support (d: distance
//     from the surface, s: along it), u = 0 on the surface built in; on the square only the
//     fluid over the same face enters a face's fit, so that it never sees the flow past a corner.
// postproc/force_measures.py computes the same two parts (cd_p_edge, cd_v_surface) on a saved
// state; doc/accuracy_studies.md ("Three force measures on the same states") compares it with the
// pair sum and a control-volume balance: of the three it is the one that converges with dr.
#pragma once
#include <mpi.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "diagnostics/forces.hpp"
#include "input/options.hpp"
#include "particles/particle_store.hpp"
#include "sph/kernels.hpp"

namespace isph {

class SurfaceForce {
public:
  /// The body (centred at the origin) of `shape` and size `diameter`.
  SurfaceForce(BodyShape shape, double diameter, int points_per_quarter = 400);

  /// This rank's share of the force on the body (the caller sums over the ranks): the pressure of
  /// its owned edge particles, the traction at the surface points with x_first <= x < x_last
  /// (its slab; every rank holds the fluid within one support of its slab). `u`, `v`: the fluid
  /// velocities to fit (owned and ghosts); `h`: the smoothing length at the body. Collective on
  /// `comm` the first time (the edge polygon is put together from every rank's edge particles).
  WallForce measure(const ParticleStore& s, std::size_t owned, const std::vector<double>& u,
                    const std::vector<double>& v, double viscosity, const Kernel& kernel, double h,
                    double x_first, double x_last, MPI_Comm comm);

  /// The quadrature points: position, outward normal, arc length.
  struct Point {
    double x, y, nx, ny, ds;
  };
  const std::vector<Point>& points() const { return points_; }

private:
  void build_polygon(const ParticleStore& s, std::size_t owned, MPI_Comm comm);
  /// du/dn and dv/dn at `q` from the fluid particles `near` (indices into s); false if the fit
  /// is singular (too few particles over the point).
  bool fit_wall_gradient(const Point& q, const ParticleStore& s, const std::vector<std::int32_t>& near,
                         const std::vector<double>& u, const std::vector<double>& v, const Kernel& kernel,
                         double h, double& dudn, double& dvdn) const;

  BodyShape shape_;
  double half_;  // D / 2
  std::vector<Point> points_;
  bool polygon_built_ = false;
  std::unordered_map<std::int64_t, std::pair<double, double>> edge_normal_ds_;  // id -> n ds
};

}  // namespace isph
