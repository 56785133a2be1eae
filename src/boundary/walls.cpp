#include "boundary/walls.hpp"

#include <stdexcept>

namespace isph {

void WallPressureRule::apply(ParticleStore& s, const std::vector<double>& offset) const {
  const std::size_t n = s.size();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a)
    if (s.kind[a] == Kind::dummy) s.p[a] = s.p[s.owner[a]] + offset[a];
}

namespace {

class CopyAlongNormal final : public WallPressureRule {
public:
  void offsets(const ParticleStore& s, double, double, std::vector<double>& offset) const override {
    offset.assign(s.size(), 0.0);
  }
};

class BodyForceBalance final : public WallPressureRule {
public:
  void offsets(const ParticleStore& s, double body_force_x, double density,
               std::vector<double>& offset) const override {
    const std::size_t n = s.size();
    offset.resize(n);
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a)
      offset[a] = s.kind[a] == Kind::dummy
                      ? density * body_force_x * (s.x[a] - s.x[s.owner[a]])
                      : 0.0;
  }
};

}  // namespace

std::unique_ptr<WallPressureRule> make_wall_pressure_rule(const std::string& name) {
  if (name == "copy_normal") return std::make_unique<CopyAlongNormal>();
  if (name == "body_force") return std::make_unique<BodyForceBalance>();
  throw std::invalid_argument("unknown wall pressure rule '" + name + "'");
}

}  // namespace isph
