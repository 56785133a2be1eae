// Wall boundary conditions (paper section 2.3): edge and dummy particles are fixed with zero
// velocity (no-slip through the viscous sums); their pressure comes from a swappable rule.
#pragma once
#include <memory>
#include <string>

#include "particles/particle_store.hpp"

namespace isph {

class WallPressureRule {
public:
  virtual ~WallPressureRule() = default;
  /// Sets the pressure of every dummy particle once the PPE has given edge and fluid pressures.
  virtual void apply(ParticleStore& particles) const = 0;
};

/// 'copy_normal': each dummy takes its edge particle's pressure, the paper's "allocated to the
/// dummy particles in their normal direction".
std::unique_ptr<WallPressureRule> make_wall_pressure_rule(const std::string& name);

}  // namespace isph
