#include "geometry/channel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "refinement/split_merge.hpp"
#include "refinement/zones.hpp"

namespace isph {

namespace {

/// scheme.dummy_pressure_point = 'foot_point': dummy d takes its pressure at the foot point of
/// its wall normal, interpolated linearly between its owner (the edge particle nearest the
/// foot) and the edge particle next to the foot on the other side, instead of the owner's
/// pressure alone. On the circle the dummy rings hold fewer particles than the edge ring, so a
/// dummy's foot lies up to half an edge spacing from its owner, and the nearest-edge pressure
/// is a first-order sample of a pressure that varies around the body; on the square and the
/// plates every dummy lies on an edge particle's normal and keeps owner_weight = 1.
void set_foot_point_partner(ParticleStore& s, std::int64_t first_edge, std::int64_t end_edge,
                            const WallPoint& foot, std::size_t d, double dr) {
  const std::int64_t o = s.owner_id[d];
  const double fx = foot.x - s.x[o], fy = foot.y - s.y[o];
  if (std::hypot(fx, fy) < 1e-9 * dr) return;  // on the owner's normal
  std::int64_t partner = -1;
  double nearest = std::numeric_limits<double>::max();
  for (std::int64_t e = first_edge; e < end_edge; ++e) {
    if (e == o) continue;
    const double ex = s.x[e] - s.x[o], ey = s.y[e] - s.y[o];
    if (fx * ex + fy * ey <= 0) continue;  // on the owner's other side
    const double dist = std::hypot(s.x[e] - foot.x, s.y[e] - foot.y);
    if (dist < nearest - 1e-12) {
      nearest = dist;
      partner = e;
    }
  }
  if (partner < 0) return;
  const double ex = s.x[partner] - s.x[o], ey = s.y[partner] - s.y[o];
  const double t = std::clamp((fx * ex + fy * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  s.partner_id[d] = partner;
  s.owner_weight[d] = 1 - t;
}

}  // namespace

Channel build_channel(const Parameters& prm) {
  const auto& g = prm.geometry;
  const RefinementZones zones(prm);
  Channel ch;
  ch.height = g.channel_height;
  ch.body = make_body(g.body, g.diameter);
  const double dr = g.dr, half_h = 0.5 * g.channel_height;
  ch.box.x_min = -g.upstream_length;
  ch.box.length_x = prm.domain_length();
  ch.box.y_min = -half_h - (g.wall_layers + 1) * dr;
  ch.box.length_y = g.channel_height + 2 * (g.wall_layers + 1) * dr;
  ParticleStore& s = ch.particles;

  // Fluid: lattice rows strictly between the plates. A graded layout is this lattice with every
  // particle in a refinement zone split as it would split on entering the zone
  // (refinement/split_merge.hpp), once per level, so its zone faces are those the run keeps:
  // each finer level fills the cells of the coarser lattice nodes inside its rectangle. Then
  // the fluid closer to the body than the clearance of its own spacing is dropped.
  // On the surface layout the lattice nodes are the multiples of dr from x = -upstream_length
  // and from the bottom plate, the first row one spacing off each plate; half a spacing behind,
  // they are the centres of those cells, the first row half a spacing off. A lattice point is
  // fluid if it lies at least fluid_clearance spacings from the body's first wall layer.
  const double inset = wall_inset_over_spacing(g);
  auto clear_of_body = [&](double x, double y, double spacing) {
    return !ch.body || ch.body->signed_distance(x, y) >= (g.fluid_clearance - inset) * spacing - 1e-12;
  };
  const long nx = std::lround(prm.domain_length() / dr);
  const long ny = std::lround(g.channel_height / dr);
  for (long j = inset > 0 ? 0 : 1; j < ny; ++j) {
    for (long i = 0; i < nx; ++i) {
      const double x = -g.upstream_length + (i + inset) * dr, y = -half_h + (j + inset) * dr;
      if (zones.uniform() && !clear_of_body(x, y, dr)) continue;
      s.push_back(x, y, Kind::fluid, Wall::none, -1, 0, 0);
    }
  }
  if (!zones.uniform()) {
    for (std::size_t a = 0; a < s.size(); ++a) zones.set_resolution(s, a, prm.physics.density);
    for (int pass = 0; pass < zones.levels(); ++pass)
      split_particles(s, zones, prm.physics.density, static_cast<std::int64_t>(s.size()));
    std::vector<char> keep(s.size(), 1);
    for (std::size_t a = 0; a < s.size() && ch.body; ++a)
      keep[a] = clear_of_body(s.x[a], s.y[a], zones.spacing(s.level[a]));
    s.compact(keep);
    for (std::size_t a = 0; a < s.size(); ++a) s.id[a] = static_cast<std::int64_t>(a);
  }
  if (g.position_noise > 0) {
    // One draw sequence in particle order from the case's seed: the same case gives the same start.
    std::mt19937_64 rng(static_cast<std::uint64_t>(g.position_noise_seed));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (std::size_t a = 0; a < s.size(); ++a) {
      const double spacing = zones.spacing(s.level[a]);
      const double radius = g.position_noise * spacing * std::sqrt(unit(rng)), angle = 2 * M_PI * unit(rng);
      const double x = ch.box.wrap_x(s.x[a] + radius * std::cos(angle));
      const double y = s.y[a] + radius * std::sin(angle);
      // Keep the first row at least half a spacing off the plates' first wall layer, and half
      // the clearance off the body's.
      if (std::fabs(y) > half_h + (inset - 0.5) * spacing) continue;
      if (ch.body && ch.body->signed_distance(x, y) < (0.5 * g.fluid_clearance - inset) * spacing) continue;
      s.x[a] = x;
      s.y[a] = y;
    }
  }
  // Plates: under each stretch of the plate at level l (the finest zone that reaches the plate
  // there, refinement.plates) a column of cells of spacing dr_l: the edge particle in the first
  // row (on the plate, or half a spacing behind it), dummies below; below those the rows of
  // each coarser level, so that every column reaches the depth of level 0's and a kernel of any
  // level finds a complete wall. Every dummy is owned by the edge particle nearest to the foot
  // of its normal.
  //  - on_surface: level m's rows at depths k dr_m, k <= wall_layers; a coarser level's rows
  //    start below the finer ones' (k dr_m > wall_layers dr_(m+1)). Columns sit at the level's
  //    lattice nodes, subsets of the finer ones, so every dummy lies on its edge's normal.
  //  - half_spacing: rows at (k + 1/2) dr_m, cells [k dr_m, (k + 1) dr_m) that tile the wall; a
  //    level with coarser rows below keeps an even count of rows (wall_layers + 1 rounded up),
  //    so the coarser cells start at its bottom. Columns sit at the level's cell centres, so a
  //    coarser dummy's foot lies midway between two finer edge particles ('foot_point': its
  //    pressure interpolated between them).
  const int finest = zones.levels();
  const bool cells = g.wall_layout == WallLayout::half_spacing;
  auto last_row = [&](int level) { return cells && level > 0 ? (g.wall_layers | 1) : g.wall_layers; };
  auto first_row_below_finer = [&](int level) {
    return cells ? (last_row(level + 1) + 1) / 2 : g.wall_layers / 2 + 1;
  };
  const double target_x = ch.box.wrap_x(0.5 * prm.domain_length());
  double best = std::numeric_limits<double>::max();
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? -1.0 : 1.0;
    const Wall wall = side == 0 ? Wall::bottom_plate : Wall::top_plate;
    std::vector<std::pair<double, std::int64_t>> edges;  // (x, index) of this plate's edge particles
    for (int level = finest; level >= 0; --level) {
      const double spacing = zones.spacing(level);
      const long columns = std::lround(prm.domain_length() / spacing);
      std::sort(edges.begin(), edges.end());  // the finer levels' edge particles, searched below
      const auto finer_end = edges.end() - edges.begin();
      for (long i = 0; i < columns; ++i) {
        const double x = -g.upstream_length + (i + inset) * spacing;
        const int plate_level = zones.plate_level(x, side == 1);
        if (plate_level < level) continue;
        std::int64_t owner = -1, partner = -1;
        if (plate_level == level) {
          owner = static_cast<std::int64_t>(s.size());
          s.push_back(x, sign * (half_h + inset * spacing), Kind::edge, wall, -1, 0, -sign);
          s.level.back() = static_cast<std::int8_t>(level);
          edges.push_back({x, owner});
          if (side == 0 && std::fabs(x - target_x) < best) {
            best = std::fabs(x - target_x);
            ch.pressure_reference_id = owner;
          }
        } else {  // below a finer stretch: the nearest finer edge particles
          const auto end = edges.begin() + finer_end;
          auto above = std::lower_bound(edges.begin(), end, std::make_pair(x - 1e-9 * spacing, std::int64_t{-1}));
          if (above == end || std::fabs(above->first - x) > 1e-9 * spacing) {
            partner = above == end ? -1 : above->second;
            if (above != edges.begin()) --above;
          }
          owner = above->second;
          if (partner == owner) partner = -1;
        }
        const int first = plate_level == level ? 1 : first_row_below_finer(level);
        for (int k = first; k <= last_row(level); ++k) {
          s.push_back(x, sign * (half_h + (k + inset) * spacing), Kind::dummy, wall, owner, 0, -sign);
          s.level.back() = static_cast<std::int8_t>(level);
          if (partner >= 0 && prm.scheme.dummy_pressure_point == DummyPressurePoint::foot_point) {
            const std::size_t d = s.size() - 1;
            s.partner_id[d] = partner;
            s.owner_weight[d] = 1 - (x - s.x[owner]) / (s.x[partner] - s.x[owner]);
          }
        }
      }
    }
  }
  // Body: edge layer on the surface (or half a spacing inside), dummy layers behind it, each dummy owned by the edge
  // particle nearest to the surface point on its normal (and, with 'foot_point', a partner),
  // at the spacing of the zone that holds the body (check_refinement: the finest).
  if (ch.body) {
    const int body_level = zones.level_at(0, 0);
    const double spacing = zones.spacing(body_level);
    const std::int64_t first_edge = static_cast<std::int64_t>(s.size());
    for (const auto& e : ch.body->edge_points(spacing, inset))
      s.push_back(e.x, e.y, Kind::edge, Wall::body, -1, e.nx, e.ny);
    const std::int64_t end_edge = static_cast<std::int64_t>(s.size());
    for (const auto& d : ch.body->dummy_points(spacing, g.wall_layers, inset)) {
      WallPoint foot = ch.body->closest_surface_point(d.x, d.y);
      foot.x -= inset * spacing * foot.nx;  // the foot on the edge layer
      foot.y -= inset * spacing * foot.ny;
      std::int64_t owner = first_edge;
      double nearest = std::numeric_limits<double>::max();
      for (std::int64_t e = first_edge; e < end_edge; ++e) {
        const double dist = std::hypot(s.x[e] - foot.x, s.y[e] - foot.y);
        if (dist < nearest - 1e-12) {
          nearest = dist;
          owner = e;
        }
      }
      s.push_back(d.x, d.y, Kind::dummy, Wall::body, owner, foot.nx, foot.ny);
      if (prm.scheme.dummy_pressure_point == DummyPressurePoint::foot_point)
        set_foot_point_partner(s, first_edge, end_edge, foot, s.size() - 1, spacing);
    }
    std::fill(s.level.begin() + first_edge, s.level.end(), static_cast<std::int8_t>(body_level));
  }
  // Each particle carries its level's h, volume and mass (one value each with no refinement).
  for (std::size_t a = 0; a < s.size(); ++a) zones.set_resolution(s, a, prm.physics.density);
  s.refresh_owner_indices();
  return ch;
}

void print_particle_counts(std::ostream& out, const Parameters& p, std::size_t fluid,
                           std::size_t edge, std::size_t dummy) {
  out << "particles: fluid " << fluid << ", edge " << edge << ", dummy " << dummy << ", total "
      << fluid + edge + dummy;
  const auto& g = p.geometry;
  const bool dr01 = std::fabs(g.dr - 0.1) < 1e-9, dr005 = std::fabs(g.dr - 0.05) < 1e-9;
  const bool l28 = std::fabs(g.downstream_length - 28) < 1e-9;
  const bool l98 = std::fabs(g.downstream_length - 98) < 1e-9;
  const char* paper = nullptr;
  if (g.body == BodyShape::square && dr01 && l28) paper = "15,608 / 682 / 2,648";
  if (g.body == BodyShape::circle && dr01 && l28) paper = "15,632 / 662 / 2,648";
  if (g.body == BodyShape::square && dr01 && l98) paper = "49,908 / 2,082 / 8,248";
  if (g.body == BodyShape::circle && dr005 && l28) paper = "63,078 / 1,332 / 5,328";
  if (paper) out << " (paper, fluid / edge / dummy: " << paper << ")";
  out << "\n";
}

}  // namespace isph
