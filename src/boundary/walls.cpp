#include "boundary/walls.hpp"

#include <stdexcept>

namespace isph {

namespace {
class CopyAlongNormal final : public WallPressureRule {
public:
  void apply(ParticleStore& s) const override {
    const std::size_t n = s.size();
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a)
      if (s.kind[a] == Kind::dummy) s.p[a] = s.p[s.owner[a]];
  }
};
}  // namespace

std::unique_ptr<WallPressureRule> make_wall_pressure_rule(const std::string& name) {
  if (name == "copy_normal") return std::make_unique<CopyAlongNormal>();
  throw std::invalid_argument("unknown wall pressure rule '" + name + "'");
}

}  // namespace isph
