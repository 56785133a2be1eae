// The true-surface force (diagnostics/surface_force.hpp) on fields whose integrals are known:
// fluid velocity u = gamma d (d the distance from the body's surface, v = 0), whose wall shear
// is mu gamma everywhere, so the viscous force is mu gamma times the perimeter; and a linear
// pressure p = a x + b y + c on the edge particles, whose force -oint p n ds on the edge polygon
// is -(a, b) times the polygon's area, with no share of the level c.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "diagnostics/surface_force.hpp"
#include "geometry/channel.hpp"
#include "input/parameters.hpp"

using namespace isph;

namespace {
struct Measured {
  WallForce whole, split;  // the force from one rank's view, and as two slabs' shares summed
  double polygon_area = 0;
};

Measured measure_on(const std::string& body, double dr, double level) {
  const Parameters p = default_parameters({"geometry.body=" + body, "geometry.dr=" + std::to_string(dr)});
  const Channel ch = build_channel(p);
  ParticleStore s = ch.particles;
  const double gamma = 2.0, a = 3.0, b = -1.5, mu = 0.05;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.u[i] = s.kind[i] == Kind::fluid ? gamma * ch.body->signed_distance(s.x[i], s.y[i]) : 0.0;
    s.v[i] = 0;
    s.p[i] = a * s.x[i] + b * s.y[i] + level;
  }
  const Kernel kernel(p.scheme.kernel);
  const double h = p.scheme.h_over_dr * p.geometry.dr, inf = std::numeric_limits<double>::infinity();
  Measured m;
  SurfaceForce whole(p.geometry.body, p.geometry.diameter);
  m.whole = whole.measure(s, s.size(), s.u, s.v, mu, kernel, h, -inf, inf, MPI_COMM_WORLD);
  SurfaceForce split(p.geometry.body, p.geometry.diameter);
  const WallForce left = split.measure(s, s.size(), s.u, s.v, mu, kernel, h, -inf, 0.0, MPI_COMM_WORLD);
  const WallForce right = split.measure(s, s.size(), s.u, s.v, mu, kernel, h, 0.0, inf, MPI_COMM_WORLD);
  m.split = {left.pressure_x, left.pressure_y, left.viscous_x + right.viscous_x, left.viscous_y + right.viscous_y};
  // The polygon through the edge particles by the shoelace formula, vertices round by angle.
  std::vector<std::pair<double, double>> edges;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.wall[i] == Wall::body && s.kind[i] == Kind::edge) edges.push_back({s.x[i], s.y[i]});
  std::sort(edges.begin(), edges.end(), [](auto& l, auto& r) {
    return std::atan2(l.second, l.first) < std::atan2(r.second, r.first);
  });
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const auto& e = edges[k];
    const auto& f = edges[(k + 1) % edges.size()];
    m.polygon_area += 0.5 * (e.first * f.second - f.first * e.second);
  }
  return m;
}
}  // namespace

TEST(SurfaceForce, WallShearAndLinearPressureIntegrateExactly) {
  const double gamma = 2.0, a = 3.0, b = -1.5, mu = 0.05;
  for (const char* body : {"circle", "square"}) {
    const double perimeter = std::string(body) == "circle" ? M_PI : 4.0;
    const double body_area = std::string(body) == "circle" ? M_PI / 4 : 1.0;
    for (double dr : {0.1, 0.05}) {
      const Measured m = measure_on(body, dr, 0.0), shifted = measure_on(body, dr, 100.0);
      std::printf("%s, dr = %g: viscous %.12f (exact %.12f), pressure %.8f %.8f (exact for the polygon %.8f %.8f; "
                  "polygon area / body area %.6f)\n", body, dr, m.whole.viscous_x, mu * gamma * perimeter,
                  m.whole.pressure_x, m.whole.pressure_y, -a * m.polygon_area, -b * m.polygon_area,
                  m.polygon_area / body_area);
      EXPECT_NEAR(m.whole.viscous_x, mu * gamma * perimeter, 1e-9) << body << " " << dr;
      EXPECT_NEAR(m.whole.viscous_y, 0.0, 1e-9) << body << " " << dr;
      EXPECT_NEAR(m.whole.pressure_x, -a * m.polygon_area, 1e-12) << body << " " << dr;
      EXPECT_NEAR(m.whole.pressure_y, -b * m.polygon_area, 1e-12) << body << " " << dr;
      EXPECT_NEAR(m.polygon_area, body_area, 2 * dr * dr) << body << " " << dr;
      // The level has no share, and two slabs' shares add up to the whole.
      EXPECT_NEAR(shifted.whole.pressure_x, m.whole.pressure_x, 1e-9) << body << " " << dr;
      EXPECT_NEAR(shifted.whole.pressure_y, m.whole.pressure_y, 1e-9) << body << " " << dr;
      EXPECT_NEAR(m.split.viscous_x, m.whole.viscous_x, 1e-12) << body << " " << dr;
      EXPECT_NEAR(m.split.pressure_x, m.whole.pressure_x, 1e-12) << body << " " << dr;
    }
  }
}
