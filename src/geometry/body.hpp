// Bluff bodies centred at the origin (paper Fig. 1): a circle of diameter D or a square of side
// D. A body supplies its wall as edge particles with outward normals, on the surface or `inset`
// spacings behind it (geometry.wall_layout), and dummy particles in concentric layers dr apart behind the
// edge layer (paper section 2.3: one edge layer and four dummy layers).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "input/options.hpp"

namespace isph {

struct WallPoint {
  double x, y;    // position
  double nx, ny;  // outward unit normal of the surface nearest to it (into the fluid)
};

class Body {
public:
  virtual ~Body() = default;
  /// Distance to the surface, positive outside the body (in the fluid).
  virtual double signed_distance(double x, double y) const = 0;
  /// The surface point nearest to (x, y).
  virtual WallPoint closest_surface_point(double x, double y) const = 0;
  /// One layer of edge particles `inset` spacings behind the surface (0: on it), spacing close
  /// to dr.
  virtual std::vector<WallPoint> edge_points(double dr, double inset) const = 0;
  /// `layers` layers of dummy particles behind the edge layer, dr apart (fewer if the body is
  /// thin).
  virtual std::vector<WallPoint> dummy_points(double dr, int layers, double inset) const = 0;
  virtual double area() const = 0;
  /// x of the rear face (where the recirculation length is measured from).
  virtual double rear_x() const = 0;
};

/// 'circle' or 'square' of size `diameter`; 'none' gives nullptr (an empty channel).
std::unique_ptr<Body> make_body(BodyShape shape, double diameter);

}  // namespace isph
