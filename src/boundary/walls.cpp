#include "boundary/walls.hpp"

#include <algorithm>
#include <stdexcept>

namespace isph {

void WallPressureRule::apply(ParticleStore& s, const std::vector<double>& offset) const {
  const std::size_t n = s.size();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a)
    if (s.kind[a] == Kind::dummy) s.p[a] = at_dummy_source(s, s.p, a) + offset[a];
}

namespace {

class CopyAlongNormal final : public WallPressureRule {
public:
  void offsets(const ParticleStore& s, double, double, double, std::vector<double>& offset) const override {
    offset.assign(s.size(), 0.0);
  }
};

class BodyForceBalance final : public WallPressureRule {
public:
  bool carries_body_force() const override { return true; }
  void offsets(const ParticleStore& s, double body_force_x, double body_force_y, double density,
               std::vector<double>& offset) const override {
    const std::size_t n = s.size();
    offset.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a)
      offset[a] = s.kind[a] == Kind::dummy
                      ? density * (body_force_x * (s.x[a] - at_dummy_source(s, s.x, a)) +
                                   body_force_y * (s.y[a] - at_dummy_source(s, s.y, a)))
                      : 0.0;
  }
};

class ExtrapolatedPressure final : public WallPressureRule {
public:
  bool extrapolates() const override { return true; }
  bool carries_body_force() const override { return true; }
  void offsets(const ParticleStore& s, double, double, double, std::vector<double>& offset) const override {
    offset.assign(s.size(), 0.0);
  }
  void apply(ParticleStore&, const std::vector<double>&) const override {}  // solved directly
};

class ZeroWallVelocity final : public WallVelocityRule {
public:
  void wall_velocities(const WallStencil&, const std::vector<double>&, const std::vector<double>&,
                       std::vector<double>&, std::vector<double>&) const override {}
  bool computes() const override { return false; }
};

class MirroredWallVelocity final : public WallVelocityRule {
public:
  void wall_velocities(const WallStencil& st, const std::vector<double>& u,
                       const std::vector<double>& v, std::vector<double>& u_out,
                       std::vector<double>& v_out) const override {
    const std::size_t rows = st.rows();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < rows; ++i) {
      double su = 0, sv = 0;
      for (std::int64_t k = st.offset[i]; k < st.offset[i + 1]; ++k) {
        su += st.weight[k] * u[st.fluid[k]];
        sv += st.weight[k] * v[st.fluid[k]];
      }
      // d_f is at least the fluid's clearance from the wall; the floor only guards a row
      // whose few fluid neighbours all lie on the surface.
      const double inv = st.weight_sum[i] > 0 && st.depth[i] > 0
                             ? st.depth[i] / (std::max(st.fluid_distance[i], 0.25 * st.depth[i]) * st.weight_sum[i])
                             : 0.0;
      u_out[st.wall[i]] = -su * inv;
      v_out[st.wall[i]] = -sv * inv;
    }
  }
  bool computes() const override { return true; }
};

}  // namespace

std::unique_ptr<WallPressureRule> make_wall_pressure_rule(WallPressure rule) {
  switch (rule) {
    case WallPressure::body_force: return std::make_unique<BodyForceBalance>();
    case WallPressure::extrapolated: return std::make_unique<ExtrapolatedPressure>();
    case WallPressure::copy_normal: break;
  }
  return std::make_unique<CopyAlongNormal>();
}

std::unique_ptr<WallVelocityRule> make_wall_velocity_rule(WallVelocity rule) {
  switch (rule) {
    case WallVelocity::extrapolated: return std::make_unique<MirroredWallVelocity>();
    case WallVelocity::zero: break;
  }
  return std::make_unique<ZeroWallVelocity>();
}

}  // namespace isph
