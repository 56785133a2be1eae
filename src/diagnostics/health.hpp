// Blow-up detection: a NaN, a speed far above any physical value, or a fluid particle inside a
// wall or the body ends the run before the bad state is written out as data.
#pragma once
#include <optional>
#include <string>

#include "geometry/body.hpp"
#include "particles/particle_store.hpp"

namespace isph {

struct HealthLimits {
  double max_speed;       // [length/time]
  double half_height;     // plates at +- half_height
  double penetration;     // a fluid particle deeper than this inside a wall surface has entered it
  const Body* body;       // may be null
};

/// A message describing the first problem found, or nothing if the state is sound.
/// Checks the first `count` particles (a rank's owned particles).
std::optional<std::string> check_health(const ParticleStore& particles, const HealthLimits& limits,
                                        std::size_t count);

}  // namespace isph
