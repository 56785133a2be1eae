#include "refinement/split_merge.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace isph {

namespace {
bool wants_finer(const ParticleStore& s, std::size_t a, const RefinementZones& zones) {
  return s.kind[a] == Kind::fluid && s.level[a] < zones.level_at(s.x[a], s.y[a]);
}
}  // namespace

std::int64_t count_splits(const ParticleStore& s, std::size_t owned, const RefinementZones& zones) {
  if (zones.uniform()) return 0;
  std::int64_t n = 0;
  for (std::size_t a = 0; a < owned; ++a) n += wants_finer(s, a, zones);
  return n;
}

std::vector<std::array<double, 4>> split_velocity_gradients(const ParticleStore& s, std::size_t owned,
                                                            const RefinementZones& zones, const CellList& cells,
                                                            const DomainBox& box, double support_over_h) {
  std::vector<std::array<double, 4>> gradients(owned, std::array<double, 4>{0, 0, 0, 0});
  const double inv_cell = 1.0 / cells.cell_width();
  const auto& members = cells.cell_particles();
  for (std::size_t a = 0; a < owned; ++a) {
    if (!wants_finer(s, a, zones)) continue;
    const double radius = support_over_h * s.h[a];
    const int rings = std::max(1, static_cast<int>(std::ceil(radius * inv_cell - 1e-12)));
    int begin[CellList::max_ring_stretches], end[CellList::max_ring_stretches];
    const int m = cells.ring_stretches(cells.cell_of(s.x[a], s.y[a]), rings, begin, end);
    // Normal equations of min sum w (u_b - u_a - G r_ba)^2, r_ba = r_b - r_a.
    double mxx = 0, mxy = 0, myy = 0, ux = 0, uy = 0, vx = 0, vy = 0;
    for (int k = 0; k < m; ++k)
      for (int j = begin[k]; j < end[k]; ++j) {
        const std::int32_t b = members[j];
        if (static_cast<std::size_t>(b) == a || s.kind[b] != Kind::fluid) continue;
        const double dx = box.wrap_dx(s.x[b] - s.x[a]), dy = box.wrap_dy(s.y[b] - s.y[a]);
        const double r = std::sqrt(dx * dx + dy * dy);
        if (r >= radius) continue;
        const double w = (1 - r / radius) * (1 - r / radius);
        const double du = s.u[b] - s.u[a], dv = s.v[b] - s.v[a];
        mxx += w * dx * dx;
        mxy += w * dx * dy;
        myy += w * dy * dy;
        ux += w * du * dx;
        uy += w * du * dy;
        vx += w * dv * dx;
        vy += w * dv * dy;
      }
    const double det = mxx * myy - mxy * mxy, trace = mxx + myy;
    if (!(det > 1e-6 * trace * trace)) continue;
    gradients[a] = {(myy * ux - mxy * uy) / det, (mxx * uy - mxy * ux) / det, (myy * vx - mxy * vy) / det,
                    (mxx * vy - mxy * vx) / det};
  }
  return gradients;
}

std::int64_t split_particles(ParticleStore& s, const RefinementZones& zones, double density,
                             std::int64_t first_new_id, const std::vector<std::array<double, 4>>* gradients) {
  if (zones.uniform()) return 0;
  const std::size_t n = s.size();
  std::int64_t splits = 0, next_id = first_new_id;
  for (std::size_t a = 0; a < n; ++a) {
    if (!wants_finer(s, a, zones)) continue;
    const double quarter = 0.25 * zones.spacing(s.level[a]);
    const double x0 = s.x[a], y0 = s.y[a], u0 = s.u[a], v0 = s.v[a];
    const double mass = s.mass[a], volume = s.volume[a];
    const std::array<double, 4> g = gradients ? gradients->at(a) : std::array<double, 4>{0, 0, 0, 0};
    s.level[a] = static_cast<std::int8_t>(s.level[a] + 1);
    zones.set_resolution(s, a, density);  // h of the finer level
    s.mass[a] = 0.25 * mass;              // quarters of the parent's own mass and volume, which
    s.volume[a] = 0.25 * volume;          // are the level's unless it absorbed a stray
    constexpr std::array<std::array<double, 2>, 4> pattern = {{{-1, -1}, {1, -1}, {-1, 1}, {1, 1}}};
    auto place = [&](std::size_t b, int d) {
      const double dx = pattern[d][0] * quarter, dy = pattern[d][1] * quarter;
      s.x[b] = x0 + dx;
      s.y[b] = y0 + dy;
      s.u[b] = u0 + (g[0] * dx + g[1] * dy);
      s.v[b] = v0 + (g[2] * dx + g[3] * dy);
    };
    for (int d = 1; d < 4; ++d) {
      s.append_copy(s, a);
      const std::size_t b = s.size() - 1;
      s.id[b] = next_id++;
      place(b, d);
    }
    place(a, 0);
    ++splits;
  }
  return splits;
}

namespace {
// Sorts a pool of (squared distance, index) by distance and keeps its `n` nearest; false when
// it holds fewer than the three partners a group or a triangle needs.
template <class Index>
bool keep_nearest(std::vector<std::pair<double, Index>>& pool, std::size_t n) {
  if (pool.size() < 3) return false;
  std::sort(pool.begin(), pool.end());
  if (pool.size() > n) pool.resize(n);
  return true;
}

// Where a merged particle may go: no closer to any other particle than `fraction` of the
// pair's mean spacing. The group's centroid keeps the first moment, but it may fall next to a
// coarse particle already there, or to another group's centroid (groups of the wider passes
// interleave): such a pair, ids the merges made, stood 0.022 finest spacings apart past a
// zone's face in the graded stress suite. A quarter of the spacing refuses such pairs; half
// refused enough groups to change the graded Poiseuille channel's lattice start (its H/20 zone's
// profile error 1.37 times the uniform run's, against 1.17 without and 1.28 with a quarter;
// over twenty noisy starts the three are alike). The store is binned once; the particles
// merges move are checked one by one at their new places.
class MergeClearance {
public:
  static constexpr double fraction = 0.25;

  MergeClearance(const ParticleStore& s, const RefinementZones& zones, const DomainBox& box,
                 const NearbyParticles* other_ranks)
      : zones_(zones), box_(box), cells_(box, zones.spacing(0)), owned_(s.size()), moved_flag_(s.size(), 0) {
    // Binned together: indices from s.size() on are the other ranks' particles.
    std::vector<double> x(s.x), y(s.y);
    if (other_ranks) {
      x.insert(x.end(), other_ranks->x.begin(), other_ranks->x.end());
      y.insert(y.end(), other_ranks->y.begin(), other_ranks->y.end());
      other_ = other_ranks;
    }
    cells_.bin(x, y);
  }

  /// True when (x, y), the place of a particle of `level` merged from `group`, is clear of
  /// every particle kept but those of the group.
  bool clear(const ParticleStore& s, const std::vector<char>& keep, double x, double y, int level,
             const std::array<std::int32_t, 4>& group) const {
    auto too_close = [&](double bx, double by, int level_b) {
      const double dx = box_.wrap_dx(bx - x), dy = by - y;
      const double least = fraction * 0.5 * (zones_.spacing(level) + zones_.spacing(level_b));
      return dx * dx + dy * dy < least * least;
    };
    auto owned_too_close = [&](std::int32_t b) {
      return keep[b] && std::find(group.begin(), group.end(), b) == group.end() && too_close(s.x[b], s.y[b], s.level[b]);
    };
    // fraction * the mean spacing is at most half of the coarsest spacing: one ring of cells.
    int begin[CellList::max_ring_stretches], end[CellList::max_ring_stretches];
    const int m = cells_.ring_stretches(cells_.cell_of(box_.wrap_x(x), y), 1, begin, end);
    const auto& members = cells_.cell_particles();
    for (int k = 0; k < m; ++k)
      for (int j = begin[k]; j < end[k]; ++j) {
        const std::size_t b = static_cast<std::size_t>(members[j]);
        if (b >= owned_) {
          const std::size_t g = b - owned_;
          if (too_close(other_->x[g], other_->y[g], other_->level[g])) return false;
        } else if (!moved_flag_[b] && owned_too_close(static_cast<std::int32_t>(b))) {
          return false;
        }
      }
    for (std::int32_t b : moved_)
      if (owned_too_close(b)) return false;
    return true;
  }

  /// Marks `a` as moved from the place it was binned at.
  void moved(std::int32_t a) {
    if (!moved_flag_[a]) moved_.push_back(a);
    moved_flag_[a] = 1;
  }

private:
  const RefinementZones& zones_;
  DomainBox box_;
  CellList cells_;
  std::size_t owned_;
  const NearbyParticles* other_ = nullptr;
  std::vector<char> moved_flag_;
  std::vector<std::int32_t> moved_;
};

// The mass-weighted centroid of `group`, across the seam.
std::array<double, 2> group_centroid(const ParticleStore& s, const std::array<std::int32_t, 4>& group,
                                     const DomainBox& box) {
  const std::int32_t a = group[0];
  double mass = 0, mx = 0, my = 0;
  for (std::int32_t b : group) {
    mass += s.mass[b];
    mx += s.mass[b] * box.wrap_dx(s.x[b] - s.x[a]);  // relative to a: the centroid across the seam
    my += s.mass[b] * (s.y[b] - s.y[a]);
  }
  return {box.wrap_x(s.x[a] + mx / mass), s.y[a] + my / mass};
}

// Merges `group` (four indices, the first the survivor) into its first particle at the group's
// centroid; marks the others for removal.
void merge_group(ParticleStore& s, const std::array<std::int32_t, 4>& group, int level,
                 const RefinementZones& zones, double density, const DomainBox& box, std::vector<char>& keep) {
  const std::int32_t a = group[0];
  double mass = 0, volume = 0, mu = 0, mv = 0, mp = 0, volume_rate = 0;
  std::int64_t id = s.id[a];
  for (std::int32_t b : group) {
    const double m = s.mass[b];
    mass += m;
    volume += s.volume[b];
    mu += m * s.u[b];
    mv += m * s.v[b];
    mp += m * s.p[b];
    volume_rate += s.volume[b] * s.divergence_before_resampling[b];
    id = std::min(id, s.id[b]);
  }
  const std::array<double, 2> centroid = group_centroid(s, group, box);
  s.x[a] = centroid[0];
  s.y[a] = centroid[1];
  s.u[a] = mu / mass;
  s.v[a] = mv / mass;
  s.p[a] = mp / mass;
  s.divergence_before_resampling[a] = volume_rate / volume;
  s.id[a] = id;
  s.level[a] = static_cast<std::int8_t>(level - 1);
  zones.set_resolution(s, a, density);  // h of the coarser level
  s.mass[a] = mass;                     // the group's own mass and volume
  s.volume[a] = volume;
  for (int k = 1; k < 4; ++k) keep[group[k]] = 0;
}

// Groups of four among the unclaimed `members`, taken in scan order (rows of the fine spacing
// from the bottom, left to right in a row), so that each group's first member is its lower-left
// one: it takes, of its eight nearest unclaimed members within `reach` coarse spacings, the
// three that make the most compact group (the least sum of squared distances from the group's
// centroid) whose centroid is clear (MergeClearance), if that group is no more spread than
// `spread_factor` squares of the fine spacing.
std::int64_t merge_in_scan_order(ParticleStore& s, std::vector<std::int32_t> members, int level,
                                 double reach, double spread_factor, const RefinementZones& zones,
                                 double density, const DomainBox& box, std::vector<char>& keep,
                                 MergeClearance& clearance) {
  const double fine = zones.spacing(level), coarse = reach * zones.spacing(level - 1);
  const double most_spread = spread_factor * (2 * fine * fine);  // a square of side s: 4 (s / sqrt 2)^2 = 2 s^2
  std::sort(members.begin(), members.end(), [&](std::int32_t a, std::int32_t b) {
    const double ra = std::floor(s.y[a] / fine), rb = std::floor(s.y[b] / fine);
    if (ra != rb) return ra < rb;
    if (s.x[a] != s.x[b]) return s.x[a] < s.x[b];
    return s.id[a] < s.id[b];
  });
  std::vector<char> claimed(members.size(), 0);
  std::int64_t merges = 0;
  constexpr std::size_t pool_size = 8;
  struct Candidate {
    double spread;
    std::array<std::int32_t, 4> group;
    std::array<std::size_t, 3> picked;
  };
  std::vector<Candidate> compact;
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (claimed[i]) continue;
    const std::int32_t a = members[i];
    // The nearest unclaimed members (offsets from a, across the seam).
    std::vector<std::pair<double, std::size_t>> pool;
    for (std::size_t j = 0; j < members.size(); ++j) {
      if (j == i || claimed[j]) continue;
      const std::int32_t b = members[j];
      const double dx = box.wrap_dx(s.x[b] - s.x[a]), dy = s.y[b] - s.y[a];
      const double r2 = dx * dx + dy * dy;
      if (r2 < coarse * coarse) pool.push_back({r2, j});
    }
    if (!keep_nearest(pool, pool_size)) continue;
    compact.clear();
    for (std::size_t p = 0; p < pool.size(); ++p)
      for (std::size_t q = p + 1; q < pool.size(); ++q)
        for (std::size_t r = q + 1; r < pool.size(); ++r) {
          double gx[4] = {0, 0, 0, 0}, gy[4] = {0, 0, 0, 0};
          const std::size_t pick[3] = {pool[p].second, pool[q].second, pool[r].second};
          for (int k = 0; k < 3; ++k) {
            gx[k + 1] = box.wrap_dx(s.x[members[pick[k]]] - s.x[a]);
            gy[k + 1] = s.y[members[pick[k]]] - s.y[a];
          }
          const double cx = 0.25 * (gx[1] + gx[2] + gx[3]), cy = 0.25 * (gy[1] + gy[2] + gy[3]);
          double spread = 0;
          for (int k = 0; k < 4; ++k) spread += (gx[k] - cx) * (gx[k] - cx) + (gy[k] - cy) * (gy[k] - cy);
          if (spread < most_spread)
            compact.push_back({spread, {a, members[pick[0]], members[pick[1]], members[pick[2]]},
                               {pick[0], pick[1], pick[2]}});
        }
    // Stable: of groups equally spread (a split's daughters are symmetric) the first found, so
    // that with every group clear the choice is that of the most compact group alone.
    std::stable_sort(compact.begin(), compact.end(),
                     [](const Candidate& l, const Candidate& r) { return l.spread < r.spread; });
    const Candidate* chosen = nullptr;
    for (const Candidate& c : compact) {
      const std::array<double, 2> centroid = group_centroid(s, c.group, box);
      if (clearance.clear(s, keep, centroid[0], centroid[1], level - 1, c.group)) {
        chosen = &c;
        break;
      }
    }
    if (!chosen) continue;  // waits for the next adaptation, when the particles have moved
    merge_group(s, chosen->group, level, zones, density, box, keep);
    clearance.moved(a);
    claimed[i] = claimed[chosen->picked[0]] = claimed[chosen->picked[1]] = claimed[chosen->picked[2]] = 1;
    ++merges;
  }
  return merges;
}
}  // namespace


namespace {
// Barycentric coordinates of the origin in the triangle (p1, p2, p3) given relative to it:
// w1 p1 + w2 p2 + w3 p3 = 0 with w1 + w2 + w3 = 1. False for a degenerate triangle.
bool barycentric_of_origin(const double px[3], const double py[3], double w[3]) {
  auto cross = [&](int i, int j) { return px[i] * py[j] - py[i] * px[j]; };
  const double c01 = cross(0, 1), c12 = cross(1, 2), c20 = cross(2, 0), area2 = c01 + c12 + c20;
  double size2 = 0;
  for (int i = 0; i < 3; ++i) size2 += px[i] * px[i] + py[i] * py[i];
  if (!(std::abs(area2) > 1e-6 * size2)) return false;
  w[0] = c12 / area2;
  w[1] = c20 / area2;
  w[2] = c01 / area2;
  return true;
}

// The strays of `level` among `left` (candidates no group took) that lie more than two outer
// spacings out of zone `level` with fewer than three others of `left` within two (no group can
// form there now, and a shear layer's fine particles leave it one by one, so none may come):
// each goes to the three fluid particles of coarser levels around it whose triangle holds it,
// the most compact such triangle of its eight nearest within two spacings of its place's level,
// in the shares of its barycentric coordinates there, so that mass, volume, momentum and the
// centroid are kept (receivers keep their places; their velocity and pressure are the
// mass-weighted means). A receiver holding more than `most_mass_over_level` times its level's
// mass takes no more. A stray with no such triangle (at a plate, between ranks) waits.
std::int64_t absorb_strays(ParticleStore& s, const std::vector<std::int32_t>& left, int level,
                           const RefinementZones& zones, double density, const DomainBox& box,
                           std::vector<char>& keep) {
  constexpr double band_spacings = 2.0, most_mass_over_level = 1.5;
  constexpr std::size_t nearest = 8;
  const double partner_reach = band_spacings * zones.spacing(level - 1);
  std::vector<std::int32_t> strays;
  for (std::size_t i = 0; i < left.size(); ++i) {
    const std::int32_t a = left[i];
    if (zones.coarsening_level(s.x[a], s.y[a], band_spacings) >= level) continue;
    int partners = 0;
    for (std::size_t j = 0; j < left.size() && partners < 3; ++j) {
      if (j == i) continue;
      const double dx = box.wrap_dx(s.x[left[j]] - s.x[a]), dy = s.y[left[j]] - s.y[a];
      partners += dx * dx + dy * dy < partner_reach * partner_reach;
    }
    if (partners < 3) strays.push_back(a);
  }
  if (strays.empty()) return 0;
  const double cell = band_spacings * zones.spacing(0);
  CellList cells(box, cell);
  cells.bin(s.x, s.y);
  const auto& members = cells.cell_particles();
  std::int64_t absorbed = 0;
  for (std::int32_t a : strays) {
    const double reach = band_spacings * zones.spacing(zones.coarsening_level(s.x[a], s.y[a]));
    int begin[CellList::max_ring_stretches], end[CellList::max_ring_stretches];
    const int m = cells.ring_stretches(cells.cell_of(s.x[a], s.y[a]), 1, begin, end);
    std::vector<std::pair<double, std::int32_t>> pool;
    for (int k = 0; k < m; ++k)
      for (int j = begin[k]; j < end[k]; ++j) {
        const std::int32_t b = members[j];
        if (!keep[b] || s.kind[b] != Kind::fluid || s.level[b] >= level) continue;
        const double ladder_mass = density * zones.spacing(s.level[b]) * zones.spacing(s.level[b]);
        if (s.mass[b] > most_mass_over_level * ladder_mass) continue;
        const double dx = box.wrap_dx(s.x[b] - s.x[a]), dy = s.y[b] - s.y[a];
        const double r2 = dx * dx + dy * dy;
        if (r2 < reach * reach) pool.push_back({r2, b});
      }
    if (!keep_nearest(pool, nearest)) continue;
    double best = std::numeric_limits<double>::infinity(), shares[3] = {0, 0, 0};
    std::array<std::int32_t, 3> chosen{};
    for (std::size_t p = 0; p < pool.size(); ++p)
      for (std::size_t q = p + 1; q < pool.size(); ++q)
        for (std::size_t r = q + 1; r < pool.size(); ++r) {
          const std::int32_t pick[3] = {pool[p].second, pool[q].second, pool[r].second};
          double px[3], py[3], w[3];
          for (int k = 0; k < 3; ++k) {
            px[k] = box.wrap_dx(s.x[pick[k]] - s.x[a]);
            py[k] = s.y[pick[k]] - s.y[a];
          }
          if (!barycentric_of_origin(px, py, w) || w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
          const double compactness = pool[p].first + pool[q].first + pool[r].first;
          if (compactness < best) {
            best = compactness;
            chosen = {pick[0], pick[1], pick[2]};
            std::copy(w, w + 3, shares);
          }
        }
    if (!(best < std::numeric_limits<double>::infinity())) continue;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t b = chosen[k];
      const double given = shares[k] * s.mass[a], mass = s.mass[b] + given;
      s.u[b] = (s.mass[b] * s.u[b] + given * s.u[a]) / mass;
      s.v[b] = (s.mass[b] * s.v[b] + given * s.v[a]) / mass;
      s.p[b] = (s.mass[b] * s.p[b] + given * s.p[a]) / mass;
      const double given_volume = shares[k] * s.volume[a];
      s.divergence_before_resampling[b] =
          (s.volume[b] * s.divergence_before_resampling[b] + given_volume * s.divergence_before_resampling[a]) /
          (s.volume[b] + given_volume);
      s.volume[b] += given_volume;
      s.mass[b] = mass;
    }
    keep[a] = 0;
    ++absorbed;
  }
  return absorbed;
}
}  // namespace

std::int64_t merge_particles(ParticleStore& s, const RefinementZones& zones, double density,
                             const DomainBox& box, StrayRule strays,
                             std::int64_t* absorbed, const NearbyParticles* other_ranks) {
  if (absorbed) *absorbed = 0;
  if (zones.uniform()) return 0;
  std::int64_t merges = 0;
  std::vector<char> keep(s.size(), 1);
  MergeClearance clearance(s, zones, box, other_ranks);
  for (int level = zones.levels(); level >= 1; --level) {
    std::vector<std::int32_t> candidates;
    for (std::size_t a = 0; a < s.size(); ++a)
      if (keep[a] && s.kind[a] == Kind::fluid && s.level[a] == level && zones.coarsening_level(s.x[a], s.y[a]) < level)
        candidates.push_back(static_cast<std::int32_t>(a));
    auto still_waiting = [&](const std::vector<std::int32_t>& from) {
      std::vector<std::int32_t> left;
      for (std::int32_t a : from)
        if (keep[a] && s.level[a] == level) left.push_back(a);
      return left;
    };
    // Compact groups first; then the candidates left, with more reach and spread allowed.
    merges += merge_in_scan_order(s, candidates, level, 1.0, 2.0, zones, density, box, keep, clearance);
    const std::vector<std::int32_t> second = still_waiting(candidates);
    merges += merge_in_scan_order(s, second, level, 1.5, 4.0, zones, density, box, keep, clearance);
    const std::vector<std::int32_t> third = still_waiting(second);
    merges += merge_in_scan_order(s, third, level, 2.0, 16.0, zones, density, box, keep, clearance);
    if (strays == StrayRule::absorb) {
      const std::int64_t n = absorb_strays(s, still_waiting(third), level, zones, density, box, keep);
      if (absorbed) *absorbed += n;
    }
  }
  if (std::find(keep.begin(), keep.end(), 0) != keep.end()) {
    s.compact(keep);
    s.refresh_owner_indices();
  }
  return merges;
}

}  // namespace isph
