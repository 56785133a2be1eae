#include "geometry/body.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace isph {

namespace {

class Circle final : public Body {
public:
  explicit Circle(double d) : radius_(0.5 * d) {}
  double signed_distance(double x, double y) const override { return std::hypot(x, y) - radius_; }
  WallPoint closest_surface_point(double x, double y) const override {
    const double theta = std::atan2(y, x);
    return {radius_ * std::cos(theta), radius_ * std::sin(theta), std::cos(theta), std::sin(theta)};
  }
  std::vector<WallPoint> edge_points(double dr, double inset) const override { return ring(radius_ - inset * dr, dr); }
  std::vector<WallPoint> dummy_points(double dr, int layers, double inset) const override {
    std::vector<WallPoint> points;
    for (int j = 1; j <= layers; ++j) {
      const double r = radius_ - (inset + j) * dr;
      if (r < 0.5 * dr) {  // the layer has shrunk to the centre
        if (r > -0.5 * dr) points.push_back({0, 0, 1, 0});
        break;
      }
      const auto layer = ring(r, dr);
      points.insert(points.end(), layer.begin(), layer.end());
    }
    return points;
  }
  double area() const override { return M_PI * radius_ * radius_; }
  double rear_x() const override { return radius_; }

private:
  // An even count puts particles at theta = 0 and pi, the rear and front stagnation points on
  // the centreline: with an odd count the stagnation streamline aims at a gap between two edge
  // particles and carries fluid into the body.
  static std::vector<WallPoint> ring(double r, double dr) {
    const int n = std::max(4, 2 * static_cast<int>(std::lround(M_PI * r / dr)));
    std::vector<WallPoint> points;
    for (int k = 0; k < n; ++k) {
      const double theta = 2 * M_PI * k / n;
      points.push_back({r * std::cos(theta), r * std::sin(theta), std::cos(theta), std::sin(theta)});
    }
    return points;
  }
  double radius_;
};

class Square final : public Body {
public:
  explicit Square(double d) : half_(0.5 * d) {}
  double signed_distance(double x, double y) const override {
    const double qx = std::fabs(x) - half_, qy = std::fabs(y) - half_;
    const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
    return outside + std::min(std::max(qx, qy), 0.0);
  }
  WallPoint closest_surface_point(double x, double y) const override {
    const double qx = std::fabs(x) - half_, qy = std::fabs(y) - half_;
    const double sx = x < 0 ? -1 : 1, sy = y < 0 ? -1 : 1;
    if (qx > 0 || qy > 0) {  // outside: clamp to the square
      const double cx = std::clamp(x, -half_, half_), cy = std::clamp(y, -half_, half_);
      return {cx, cy, qx > 0 ? sx : 0, qy > 0 ? sy : 0};
    }
    if (qx > qy) return {sx * half_, y, sx, 0};  // nearest face is a vertical one
    if (qy > qx) return {x, sy * half_, 0, sy};
    return {sx * half_, sy * half_, sx / M_SQRT2, sy / M_SQRT2};  // on the diagonal: the corner
  }
  // The spacing divides the side, so an inset of half a spacing puts the edge layer on the
  // centres of the cells along the faces.
  std::vector<WallPoint> edge_points(double dr, double inset) const override {
    return perimeter(half_ - inset * spacing_of(dr), spacing_of(dr));
  }
  std::vector<WallPoint> dummy_points(double dr, int layers, double inset) const override {
    const double spacing = spacing_of(dr);
    std::vector<WallPoint> points;
    for (int j = 1; j <= layers; ++j) {
      const double s = half_ - (inset + j) * spacing;
      if (s < 0.25 * spacing) {
        if (s > -0.25 * spacing) points.push_back({0, 0, 1, 0});
        break;
      }
      const auto layer = perimeter(s, spacing);
      points.insert(points.end(), layer.begin(), layer.end());
    }
    return points;
  }
  double area() const override { return 4 * half_ * half_; }
  double rear_x() const override { return half_; }

private:
  double spacing_of(double dr) const { return (2 * half_) / std::max(1L, std::lround(2 * half_ / dr)); }
  // Points on the square of half-side s, corners included, anticlockwise from (-s, -s).
  static std::vector<WallPoint> perimeter(double s, double spacing) {
    const int m = std::max(1, static_cast<int>(std::lround(2 * s / spacing)));
    std::vector<WallPoint> points;
    const double corner[4][2] = {{-s, -s}, {s, -s}, {s, s}, {-s, s}};
    const double along[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    const double outward[4][2] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};
    for (int side = 0; side < 4; ++side) {
      for (int i = 0; i < m; ++i) {
        const double x = corner[side][0] + i * spacing * along[side][0];
        const double y = corner[side][1] + i * spacing * along[side][1];
        double nx = outward[side][0], ny = outward[side][1];
        if (i == 0) {  // a corner: the normal bisects the two faces
          const int prev = (side + 3) % 4;
          nx = (outward[side][0] + outward[prev][0]) / M_SQRT2;
          ny = (outward[side][1] + outward[prev][1]) / M_SQRT2;
        }
        points.push_back({x, y, nx, ny});
      }
    }
    return points;
  }
  double half_;
};

}  // namespace

std::unique_ptr<Body> make_body(BodyShape shape, double diameter) {
  switch (shape) {
    case BodyShape::circle: return std::make_unique<Circle>(diameter);
    case BodyShape::square: return std::make_unique<Square>(diameter);
    case BodyShape::none: break;
  }
  return nullptr;
}

}  // namespace isph
