// Channel geometry (Fig. 1, sections 3.1 and 2.3): wall layers, owners along the normal, fluid
// clear of the body, counts.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/channel.hpp"

using namespace isph;

namespace {
// The channel with `body` in wall layout `layout` (geometry.wall_layout): walls at their depth,
// owners along the normal, fluid clear of the body and filling the rest.
void check_channel(const std::string& body, const std::string& layout = "on_surface") {
  const Parameters p = default_parameters({"geometry.body=" + body, "geometry.wall_layout=" + layout,
                                           "scheme.wall_velocity=extrapolated"});
  const Channel ch = build_channel(p);
  const ParticleStore& s = ch.particles;
  const double dr = p.geometry.dr, inset = layout == "half_spacing" ? 0.5 * dr : 0.0;
  const long nx = std::lround(p.domain_length() / dr);  // 310 columns
  std::size_t plate_edges = 0, plate_dummies = 0, body_edges = 0;
  double fluid_volume = 0;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.kind[a] == Kind::fluid) {
      fluid_volume += s.volume[a];
      EXPECT_LT(std::fabs(s.y[a]), 2.5 + inset - dr + 1e-12);  // a spacing from the first wall layer
      EXPECT_GE(ch.body->signed_distance(s.x[a], s.y[a]), 0.5 * dr - inset - 1e-12);
      continue;
    }
    const bool plate = s.wall[a] != Wall::body;
    if (s.kind[a] == Kind::edge) {
      plate ? ++plate_edges : ++body_edges;
      EXPECT_NEAR(ch.distance_to_wall(s.wall[a], s.x[a], s.y[a]), -inset, 1e-12);
      continue;
    }
    plate_dummies += plate;
    const std::int32_t o = s.owner[a];
    ASSERT_GE(o, 0);
    EXPECT_EQ(s.kind[o], Kind::edge);
    EXPECT_EQ(s.wall[o], s.wall[a]);
    if (plate) {
      EXPECT_DOUBLE_EQ(s.x[o], s.x[a]);  // straight along the plate normal
    } else {
      // The owner is the edge particle nearest the dummy's foot on the edge layer, within half a
      // spacing.
      const WallPoint foot = ch.body->closest_surface_point(s.x[a], s.y[a]);
      EXPECT_LT(std::hypot(s.x[o] - (foot.x - inset * foot.nx), s.y[o] - (foot.y - inset * foot.ny)), 0.6 * dr);
    }
  }
  EXPECT_EQ(plate_edges, static_cast<std::size_t>(2 * nx));
  EXPECT_EQ(plate_dummies, static_cast<std::size_t>(2 * nx * p.geometry.wall_layers));
  EXPECT_NEAR(static_cast<double>(body_edges), M_PI * (body == "square" ? 4 / M_PI : 1.0) * (1 - 2 * inset) / dr, 2.0);
  // Fluid fills the channel less the body (on the surface: less the plates' half cells), to
  // within a row of particles around the body; the square's faces lie on cell faces, so with
  // half-spacing walls it fills it exactly.
  const double open_area = (p.geometry.channel_height - (inset > 0 ? 0.0 : dr)) * p.domain_length() - ch.body->area();
  EXPECT_NEAR(fluid_volume / open_area, 1.0, layout == "half_spacing" && body == "square" ? 1e-12 : 0.01);
}
}  // namespace

TEST(Geometry, CircleChannel) { check_channel("circle"); }
TEST(Geometry, SquareChannel) { check_channel("square"); }
TEST(Geometry, CircleChannelWithHalfSpacingWalls) { check_channel("circle", "half_spacing"); }
TEST(Geometry, SquareChannelWithHalfSpacingWalls) { check_channel("square", "half_spacing"); }

TEST(Geometry, SquareEdgesIncludeTheCorners) {
  auto square = make_body(BodyShape::square, 1.0);
  int corners = 0;
  for (const auto& e : square->edge_points(0.1, 0.0))
    if (std::fabs(std::fabs(e.x) - 0.5) < 1e-12 && std::fabs(std::fabs(e.y) - 0.5) < 1e-12) {
      ++corners;
      EXPECT_NEAR(std::hypot(e.nx, e.ny), 1.0, 1e-12);
      EXPECT_NEAR(std::fabs(e.nx), M_SQRT1_2, 1e-12);
    }
  EXPECT_EQ(corners, 4);
  EXPECT_EQ(square->edge_points(0.1, 0.0).size(), 40u);
}

TEST(Geometry, CircleRingsHaveStagnationPointsOnTheCentreline) {
  auto circle = make_body(BodyShape::circle, 1.0);
  bool front = false, rear = false;
  for (const auto& e : circle->edge_points(0.1, 0.0)) {
    front = front || (std::fabs(e.x + 0.5) < 1e-12 && std::fabs(e.y) < 1e-12);
    rear = rear || (std::fabs(e.x - 0.5) < 1e-12 && std::fabs(e.y) < 1e-12);
  }
  EXPECT_TRUE(front);
  EXPECT_TRUE(rear);
}
