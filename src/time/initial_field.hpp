// Start from another run's state (grid sequencing): the fluid velocity and pressure of a
// restart file of the same channel and body, at any spacing, interpolated onto this run's
// particles. A steady Re = 20 run at D/40 started from the converged D/20 state only has to
// settle the finer-scale error, instead of developing the wake from the Poiseuille start
// (README, "Starting from a coarser run").
#pragma once
#include <cstddef>
#include <string>

#include "geometry/channel.hpp"
#include "input/parameters.hpp"

namespace isph {

struct InitialField {
  std::string source;       // the restart file
  double source_time = 0;   // t of the source state
  double source_dr = 0;     // its particle spacing (from the plates' edge particles)
  double body_force = 0;    // its F_e: the flow-rate control's value to start from
  std::size_t interpolated = 0;  // fluid particles given the source's velocity
  std::size_t at_rest = 0;       // fluid particles outside the source's fluid (u = 0)
};

/// Sets u, v, p of the fluid particles of `channel` from the fluid of the restart file
/// `path` (MLS interpolation with the case's kernel at h = scheme.h_over_dr x the source's
/// spacing); wall particles keep u = v = 0. Throws InputError at time.initial_velocity_file
/// if the file is not a restart of this channel and body (plate
/// positions and spacing, domain length, body surface) or if its fluid misses more than 1 %
/// of this run's fluid particles.
InitialField interpolate_initial_field(const std::string& path, const Parameters& params,
                                       Channel& channel);

}  // namespace isph
