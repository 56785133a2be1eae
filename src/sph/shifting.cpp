#include "sph/shifting.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace isph {

namespace {

class NoShifting final : public ParticleShifting {
public:
  bool moves_particles() const override { return false; }
  void shift(const NeighbourList&, const DomainBox&, double, double, double, ParticleStore&) override {}
};

class XuShifting final : public ParticleShifting {
public:
  explicit XuShifting(double c) : c_(c) {}
  void shift(const NeighbourList& list, const DomainBox& box, double max_speed, double dt,
             double volume, ParticleStore& s) override {
    const std::size_t n = list.rows();
    shift_x_.assign(n, 0.0);
    shift_y_.assign(n, 0.0);
    velocity_x_.resize(n);
    velocity_y_.resize(n);
    const double alpha = max_speed * dt;
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      const std::int64_t begin = list.offset[a], end = list.offset[a + 1];
      if (begin == end) continue;
      double mean_distance = 0;
      for (std::int64_t k = begin; k < end; ++k) {
        const std::int32_t b = list.index[k];
        const double dx = box.wrap_dx(s.x[a] - s.x[b]), dy = box.wrap_dy(s.y[a] - s.y[b]);
        mean_distance += std::sqrt(dx * dx + dy * dy);  // not std::hypot: 10x slower, no gain here
      }
      mean_distance /= static_cast<double>(end - begin);
      double sx = 0, sy = 0;
      for (std::int64_t k = begin; k < end; ++k) {
        const std::int32_t b = list.index[k];
        const double dx = box.wrap_dx(s.x[a] - s.x[b]), dy = box.wrap_dy(s.y[a] - s.y[b]);
        const double r2 = dx * dx + dy * dy;
        if (r2 <= 0) continue;
        const double w = mean_distance * mean_distance / (r2 * std::sqrt(r2));
        sx += w * dx;
        sy += w * dy;
      }
      shift_x_[a] = c_ * alpha * sx;
      shift_y_[a] = c_ * alpha * sy;
    }
    // Velocity carried to the shifted position, (dr . grad) u with grad u = sum V u_ba grad W.
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      double dudx = 0, dudy = 0, dvdx = 0, dvdy = 0;
      for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
        const std::int32_t b = list.index[k];
        const double wx = volume * list.F[k] * list.dx[k], wy = volume * list.F[k] * list.dy[k];
        dudx += (s.u[b] - s.u[a]) * wx;
        dudy += (s.u[b] - s.u[a]) * wy;
        dvdx += (s.v[b] - s.v[a]) * wx;
        dvdy += (s.v[b] - s.v[a]) * wy;
      }
      velocity_x_[a] = s.u[a] + shift_x_[a] * dudx + shift_y_[a] * dudy;
      velocity_y_[a] = s.v[a] + shift_x_[a] * dvdx + shift_y_[a] * dvdy;
    }
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      s.x[a] = box.wrap_x(s.x[a] + shift_x_[a]);
      s.y[a] += shift_y_[a];
      s.u[a] = velocity_x_[a];
      s.v[a] = velocity_y_[a];
    }
  }

private:
  double c_;
  std::vector<double> shift_x_, shift_y_;
  std::vector<double> velocity_x_, velocity_y_;
};

}  // namespace

std::unique_ptr<ParticleShifting> make_shifting(const std::string& name, double coefficient) {
  if (name == "none") return std::make_unique<NoShifting>();
  if (name == "xu2009") return std::make_unique<XuShifting>(coefficient);
  throw std::invalid_argument("unknown shifting '" + name + "'");
}

}  // namespace isph
