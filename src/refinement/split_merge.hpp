// Refinement and coarsening as particles move between zones (refinement/zones.hpp).
//
// Split (after Vacondio et al. 2013 and Hu et al. 2019, the square pattern of Feldman & Bonet
// 2007 in 2-D): a fluid particle of level l whose position lies in a zone of a finer level is
// replaced by four daughters of level l + 1 at its position +-(dr_l / 4, dr_l / 4), the
// centres of the four quarters of its square, each with a quarter of its mass and volume, its
// pressure, h_(l+1) = h_l / 2, and the parent's velocity extended linearly to its place,
// u_d = u_a + (grad u)_a (r_d - r_a), with the gradient from a least-squares fit to the fluid
// within the parent's support (split_velocity_gradients): the parent's own velocity would be
// off the sheared field by (grad u) dr / 4 at each daughter. Mass, momentum (the offsets
// cancel) and the centroid are kept exactly (the quarters are exact in binary). The pattern makes the daughters of neighbouring
// parents a regular lattice of spacing dr_(l+1), so the h ratio 1/2 is the level's; unlike
// Vacondio et al. we do not tune the h ratio, because the daughters must meet the particles of
// the finer zone at that zone's h (Refinement.SplitPatternFillsAZoneWithItsOwnLattice measures
// the choice: the density error of a zone of split parents, against the isolated split's).
//
// Merge (the inverse, as in Hu et al. 2019): four fluid particles of level l that have left
// zone l by more than one spacing dr_(l-1) (RefinementZones::coarsening_level) become one particle of level l - 1 with their summed mass and volume
// at their mass-weighted centroid, with the mass-weighted mean velocity (momentum kept) and
// pressure, and the smallest of their ids. Candidates are taken in scan order (rows of the fine
// spacing, left to right), each with the three of its eight nearest unclaimed candidates within
// dr_(l-1) that make the most compact group, if that group is no more spread than twice a
// square of side dr_l (a group of one parent's daughters is that square); then the candidates
// left, within 1.5 dr_(l-1) and four squares' spread, then within 2 dr_(l-1) and sixteen. A
// group whose centroid would lie closer to another particle than a quarter of the pair's mean
// spacing is refused (the next most compact one is tried): a centroid keeps the first moment but may
// fall beside a coarse particle or another group's centroid. A
// candidate without a group waits for the next adaptation (a few fine particles ride in the coarse band
// until then, with their own h and volume, which the operators take as they are).
//
// Strays (refinement.strays = 'absorb'): a fine particle that a shear layer sheds alone finds
// no three others of its level and rides on far from its zone (at Re = 100, D/40 particles
// reach the far end of the channel). Merging preserves the count of fine particles modulo
// four, so no rule that keeps every mass on its level's ladder (a parent's quarter) removes a
// lone one. Such a stray, two outer spacings out of its zone with no three partners within
// two, goes to the three coarser fluid particles whose triangle holds it, in the shares of its
// barycentric coordinates: mass, volume, momentum and centroid are kept exactly, the receivers
// carry a little more than their level's mass (one above 1.5 times it takes no more: a bound on
// the disorder), and a receiver that later splits passes quarters of its own mass on. Vacondio et al. (2013)
// merge a particle with its nearest neighbour into one at the pair's centroid; the receivers
// here keep their places, so the coarse lattice is not disturbed.
//
// Each rank adapts its own particles only (no ghosts present): a split is local, and a merge
// takes owned candidates only, so a group cut by a slab boundary waits until migration brings
// it onto one rank; its place is kept clear of the other ranks' particles near the slab faces
// as well (NearbyParticles). New ids are handed out from a global counter (the caller's first_new_id).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"
#include "refinement/zones.hpp"

namespace isph {

/// Owned fluid particles (the first `owned`) whose level is below their zone's.
std::int64_t count_splits(const ParticleStore& s, std::size_t owned, const RefinementZones& zones);

/// The velocity gradient (du/dx, du/dy, dv/dx, dv/dy) of each owned particle count_splits
/// counts (zero for the others): the weighted least-squares fit of a linear field to the fluid
/// particles within its kernel support (support_over_h h_a, weight (1 - r/R)^2; exact for a
/// linear field, one-sided stencils included), found in `cells` binned over the store (owned and
/// ghosts). Zero where the fit is singular.
std::vector<std::array<double, 4>> split_velocity_gradients(const ParticleStore& s, std::size_t owned,
                                                            const RefinementZones& zones, const CellList& cells,
                                                            const DomainBox& box, double support_over_h);

/// Splits those particles once (one level); daughters get ids first_new_id, first_new_id + 1, ...
/// in particle order and are appended after the owned particles (the store must hold no
/// ghosts). With `gradients` (one per particle, split_velocity_gradients) the daughters'
/// velocities are the parent's extended linearly; without, the parent's. Returns the number
/// of parents split.
std::int64_t split_particles(ParticleStore& s, const RefinementZones& zones, double density,
                             std::int64_t first_new_id,
                             const std::vector<std::array<double, 4>>* gradients = nullptr);

/// Places and levels of the other ranks' particles near this rank's slab faces (its ghosts at
/// adaptation time): merged particles keep clear of them too.
struct NearbyParticles {
  std::vector<double> x, y;
  std::vector<std::int8_t> level;
};

/// Merges groups of four (see above) among the particles of the store (no ghosts), finest
/// level first, and with StrayRule::absorb lets the coarser fluid absorb the strays (see
/// above) after each level's groups; the store is compacted. Returns the number of merged
/// groups; `absorbed` (if given) receives the number of strays absorbed; `other_ranks` (if given)
/// holds the other ranks' particles a merged particle must keep clear of.
std::int64_t merge_particles(ParticleStore& s, const RefinementZones& zones, double density,
                             const DomainBox& box, StrayRule strays = StrayRule::wait, std::int64_t* absorbed = nullptr,
                             const NearbyParticles* other_ranks = nullptr);

}  // namespace isph
