#include "time/initial_field.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "io/hdf5_io.hpp"
#include "sph/interpolation.hpp"

namespace isph {

namespace {
// The file does not fit the case: an input error at time.initial_velocity_file.
struct Mismatch {
  const Parameters& params;
  const std::string& path;
  [[noreturn]] void operator()(const std::string& why) const {
    params.reject("time.initial_velocity_file", "'" + path + "': " + why);
  }
};

// Whether a source's edge particle at `distance` from this case's surface sits where an edge
// particle of spacing up to dr would: from on the surface to half a spacing behind it
// (geometry.wall_layout, the source's own; a graded source's body is finer than its plates).
bool edge_on_wall(double distance, double dr, double tolerance) {
  return distance <= tolerance && distance >= -0.5 * dr - tolerance;
}

// The source's spacing from the bottom plate's edge layer (one edge particle per dr along the
// periodic length), after checking both plates sit where this case's plates are.
double source_spacing(const Mismatch& mismatch, const ParticleStore& s, const Channel& channel,
                      double length) {
  std::size_t plate_edges = 0;
  double x_lo = 1e300, x_hi = -1e300;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.kind[a] != Kind::edge || s.wall[a] != Wall::bottom_plate) continue;
    ++plate_edges;
    x_lo = std::min(x_lo, s.x[a]);
    x_hi = std::max(x_hi, s.x[a]);
  }
  if (plate_edges < 4) mismatch("it holds no channel plates: not a restart file of a channel run");
  const double dr = length / static_cast<double>(plate_edges);
  for (std::size_t a = 0; a < s.size(); ++a)
    if (s.kind[a] == Kind::edge && (s.wall[a] == Wall::bottom_plate || s.wall[a] == Wall::top_plate) &&
        !edge_on_wall(channel.distance_to_wall(s.wall[a], s.x[a], s.y[a]), dr, 1e-6 * channel.height)) {
      mismatch("its plates are not at y = -H/2, +H/2 of this case (channel_height differs)");
      break;
    }
  const DomainBox& box = channel.box;
  if (x_lo < box.x_min - 1e-6 * length || x_hi > box.x_min + length ||
      std::fabs((x_hi - x_lo) - (length - dr)) > 1e-6 * length) {
    std::ostringstream why;
    why << "its plates span x = " << x_lo << " .. " << x_hi << ", not the periodic length " << length
        << " from x = " << box.x_min << " of this case (upstream/downstream_length differ)";
    mismatch(why.str());
  }
  return dr;
}

void check_body(const Mismatch& mismatch, const ParticleStore& s, const Channel& channel, double source_dr,
                double tolerance) {
  std::size_t body_edges = 0;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.kind[a] != Kind::edge || s.wall[a] != Wall::body) continue;
    ++body_edges;
    if (!channel.body) mismatch("it has a body and this case has none");
    const double d = channel.distance_to_wall(Wall::body, s.x[a], s.y[a]);
    if (!edge_on_wall(d, source_dr, tolerance)) {
      std::ostringstream why;
      why << "its body's edge particle at (" << s.x[a] << ", " << s.y[a] << ") lies " << d
          << " from this case's body surface (body, diameter or position differ)";
      mismatch(why.str());
    }
  }
  if (channel.body && body_edges == 0) mismatch("this case has a body and the file has none");
}
}  // namespace

InitialField interpolate_initial_field(const std::string& path, const Parameters& params,
                                       Channel& channel) {
  const Mismatch mismatch{params, path};
  RestartState source;
  try {
    source = read_restart(path);
  } catch (const std::runtime_error& e) {
    mismatch(std::string("not a restart file (") + e.what() + ")");
  }
  ParticleStore& s = source.particles;
  InitialField field;
  field.source = path;
  field.source_time = source.step_state.time;
  field.body_force = source.step_state.body_force;
  field.source_dr = source_spacing(mismatch, s, channel, params.domain_length());
  check_body(mismatch, s, channel, field.source_dr, 0.25 * std::min(field.source_dr, params.geometry.dr));

  ParticleStore& target = channel.particles;
  std::vector<double> X, Y;
  std::vector<std::size_t> fluid;
  for (std::size_t a = 0; a < target.size(); ++a) {
    target.u[a] = target.v[a] = target.p[a] = 0;
    if (target.kind[a] != Kind::fluid) continue;
    fluid.push_back(a);
    X.push_back(target.x[a]);
    Y.push_back(target.y[a]);
  }
  // The source's particles interpolate with this case's kernel and h over their own spacing
  // (sqrt V_b, exact for a square lattice cell).
  for (std::size_t b = 0; b < s.size(); ++b) s.h[b] = params.scheme.h_over_dr * std::sqrt(s.volume[b]);
  const PointValues values = interpolate_fluid(s, channel.box, params.scheme.kernel, Interpolation::mls, X, Y);
  for (std::size_t k = 0; k < fluid.size(); ++k) {
    if (!values.valid[k]) {
      ++field.at_rest;  // next to a wall where the source has no fluid: the wall's velocity
      continue;
    }
    target.u[fluid[k]] = values.u[k];
    target.v[fluid[k]] = values.v[k];
    target.p[fluid[k]] = values.p[k];
    ++field.interpolated;
  }
  if (field.at_rest > fluid.size() / 100) {
    std::ostringstream why;
    why << field.at_rest << " of this case's " << fluid.size()
        << " fluid particles lie outside the file's fluid";
    mismatch(why.str());
  }
  return field;
}

}  // namespace isph
