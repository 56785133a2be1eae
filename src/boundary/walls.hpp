// Wall boundary conditions (paper section 2.3): edge and dummy particles are fixed with zero
// velocity (no-slip through the viscous sums); the pressure of a dummy particle follows from its
// edge particle's by a swappable rule of the affine form p_dummy = p_edge + offset_dummy, so the
// PPE can carry the offsets to its right-hand side.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "particles/particle_store.hpp"

namespace isph {

class WallPressureRule {
public:
  virtual ~WallPressureRule() = default;
  /// offset[d] for every dummy d (0 elsewhere) given the driving body force F_e (along x).
  virtual void offsets(const ParticleStore& particles, double body_force_x, double density,
                       std::vector<double>& offset) const = 0;
  /// Sets every dummy's pressure to its edge particle's plus its offset.
  void apply(ParticleStore& particles, const std::vector<double>& offset) const;
};

/// 'copy_normal': offset 0, the paper's "allocated to the dummy particles in their normal
///   direction" (dp/dn = 0 at the wall).
/// 'body_force': offset rho F_e . (r_dummy - r_edge), the wall-normal momentum balance
///   dp/dn = rho F_e . n of a wall at rest (viscous part neglected), so the driving force does
///   not push fluid into the front of the body.
std::unique_ptr<WallPressureRule> make_wall_pressure_rule(const std::string& name);

}  // namespace isph
