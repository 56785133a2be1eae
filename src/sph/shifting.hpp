// Particle shifting: after the move, nudge fluid particles away from crowded neighbourhoods so
// the distribution stays near-uniform. Pure projection ISPH (the paper's scheme) only keeps the
// velocity divergence-free, not the particle spacing: at a stagnation point the incoming column
// of particles compresses (to well under dr in front of the cylinder by t = 1) and is pushed
// through the wall (run/scheme_variants shows the resulting blow-ups). Xu, Stansby & Laurence (2009), J. Comput. Phys. 228, Eq. (23):
//   dr_a = C alpha sum_b (rbar_a^2 / r_ab^2) n_ab,  alpha = max|u| dt,  rbar_a the mean
//   neighbour distance, n_ab = r_ab / r_ab,
// then u_a += (dr_a . grad) u_a (their Eq. 24, first-order Taylor correction).
// Wall particles are neighbours but are not shifted, so they also push fluid off the walls.
#pragma once
#include <memory>
#include <string>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

namespace isph {

class ParticleShifting {
public:
  virtual ~ParticleShifting() = default;
  /// Whether shift() moves anything (if not, the caller need not refresh ghost positions).
  virtual bool moves_particles() const { return true; }
  /// Shifts the fluid particles with a row in `list` (positions already moved this step, ghosts'
  /// too; pairs from this step's list).
  virtual void shift(const NeighbourList& list, const DomainBox& box, double max_speed, double dt,
                     double volume, ParticleStore& particles) = 0;
};

/// 'none' (the paper) or 'xu2009' with coefficient C.
std::unique_ptr<ParticleShifting> make_shifting(const std::string& name, double coefficient);

}  // namespace isph
