// Particle shifting: after the move, nudge fluid particles away from crowded neighbourhoods so
// the distribution stays near-uniform. Pure projection ISPH (the paper's scheme) only keeps the
// velocity divergence-free, not the particle spacing: at a stagnation point the incoming column
// of particles compresses (to well under dr in front of the cylinder by t = 1) and is pushed
// through the wall (studies/scheme_variants shows the resulting blow-ups). Two laws (sph/shifting.cpp):
//   Xu, Stansby & Laurence (2009), J. Comput. Phys. 228, Eq. (23):
//     dr_a = C alpha sum_b (rbar_a^2 / r_ab^2) n_ab,  alpha = max|u| dt,  rbar_a the mean
//     neighbour distance, n_ab = r_ab / r_ab;
//   Fickian, Lind et al. (2012), J. Comput. Phys. 231: dr_a = -D grad C_a, C the particle
//     concentration, D = A h |u_a| dt;
// then u_a += (dr_a . grad) u_a (Xu et al. Eq. 24, first-order Taylor correction), the gradient
// plain, as they take it, or corrected (exact for a linear field, as the operators' own: a plain
// gradient at a zone face, with its one-sided neighbourhood of two volumes, is off by O(1)).
// Wall particles are neighbours but are not shifted, so they also push fluid off the walls.
#pragma once
#include <memory>

#include "input/options.hpp"
#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"
#include "sph/gradient_correction.hpp"

namespace isph {

class ParticleShifting {
public:
  virtual ~ParticleShifting() = default;
  /// Whether shift() moves anything (if not, the caller need not refresh ghost positions).
  virtual bool moves_particles() const { return true; }
  /// Shifts the fluid particles with a row in `list` (positions already moved this step, ghosts'
  /// too; pairs from this step's list). `taylor_gradient`: the rows' kernel gradient correction
  /// for the Taylor term, or nullptr for the plain gradient.
  virtual void shift(const NeighbourList& list, const DomainBox& box, double max_speed, double dt,
                     ParticleStore& particles, const Renormalisation* taylor_gradient = nullptr) = 0;
};

/// Which law and its constants (scheme group of the namelist).
struct ShiftingChoice {
  ShiftingLaw law = ShiftingLaw::none;
  double xu_coefficient = 0.04;    // C of Xu et al. (2009) Eq. 23
  double fickian_coefficient = 6;  // A in D = A h_a |u| dt (Fickian law)
  KernelType kernel = KernelType::quintic;  // the run's kernel (Fickian law)
  double h_over_dr = 1.3;          // h over the local spacing (Fickian law's W(dr))
};
std::unique_ptr<ParticleShifting> make_shifting(const ShiftingChoice& choice);

}  // namespace isph
