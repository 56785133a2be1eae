// The periodic closed channel of the paper (Fig. 1, sections 3.1 and 4.1): plates at
// y = -H/2 and +H/2 with one edge layer and `wall_layers` dummy layers each, a body at the
// origin, fluid on a regular lattice of spacing dr aligned with the body centre, periodic in x
// on [-upstream_length, downstream_length).
#pragma once
#include <cstdint>
#include <memory>
#include <ostream>

#include "geometry/body.hpp"
#include "input/parameters.hpp"
#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

namespace isph {

struct Channel {
  ParticleStore particles;
  DomainBox box;
  std::unique_ptr<Body> body;      // nullptr for an empty channel
  std::int64_t pressure_reference_id = -1;  // edge particle whose pressure is pinned to 0
  double height = 0;               // H

  /// Signed distance of (x, y) from the surface of `wall` (plates at y = -H/2, +H/2, or the
  /// body), positive on the fluid side.
  double distance_to_wall(Wall wall, double x, double y) const {
    switch (wall) {
      case Wall::bottom_plate: return y + 0.5 * height;
      case Wall::top_plate: return 0.5 * height - y;
      case Wall::body: return body ? body->signed_distance(x, y) : 0.0;
      case Wall::none: break;
    }
    return 0.0;
  }
};

/// Builds the initial particle set (velocities zero).
Channel build_channel(const Parameters& p);

/// Prints fluid / edge / dummy counts beside the paper's for the matching case.
void print_particle_counts(std::ostream& out, const Parameters& p, std::size_t fluid,
                           std::size_t edge, std::size_t dummy);

}  // namespace isph
