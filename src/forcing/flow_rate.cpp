#include "forcing/flow_rate.hpp"

#include "util/parallel.hpp"

namespace isph {

double bulk_velocity(const ParticleStore& s, const std::vector<double>& u, double channel_area,
                     std::size_t count) {
  const double sum = deterministic_sum(count, [&](std::size_t a) {
    return s.kind[a] == Kind::fluid ? u[a] * s.volume[a] : 0.0;
  });
  return sum / channel_area;
}

double fluid_volume(const ParticleStore& s, std::size_t count) {
  return deterministic_sum(count, [&](std::size_t a) { return s.kind[a] == Kind::fluid ? s.volume[a] : 0.0; });
}

}  // namespace isph
