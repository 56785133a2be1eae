// Structure-of-arrays particle store. Wall particles (edge and dummy) sit in the same arrays as
// the fluid so neighbour loops see one contiguous set; `reorder` applies a permutation to every
// field so particles that are close in space are close in memory.
#pragma once
#include <cstdint>
#include <vector>

namespace isph {

enum class Kind : std::int8_t { fluid = 0, edge = 1, dummy = 2 };

/// Which wall a wall particle belongs to (fluid: none).
enum class Wall : std::int8_t { none = 0, bottom_plate = 1, top_plate = 2, body = 3 };

struct ParticleStore {
  std::vector<double> x, y;    // position [length]
  std::vector<double> u, v;    // velocity [length/time]
  std::vector<double> p;       // pressure [mass/time^2] (2-D)
  std::vector<Kind> kind;
  std::vector<Wall> wall;
  std::vector<std::int64_t> id;        // permanent label, 0..N-1
  std::vector<std::int64_t> owner_id;  // dummy: id of its edge particle on the wall normal; else -1
  std::vector<double> normal_x, normal_y;  // wall particles: outward wall normal (into the fluid)
  // dummy with scheme.dummy_pressure_point = 'foot_point': the second edge particle around the
  // foot point of its wall normal (-1: none) and the owner's share of the interpolation,
  // p_dummy = owner_weight p_owner + (1 - owner_weight) p_partner (+ the rule's offset).
  std::vector<std::int64_t> partner_id;
  std::vector<double> owner_weight;
  std::vector<std::int32_t> owner;         // index of owner_id after the last reorder
  std::vector<std::int32_t> partner;       // index of partner_id after the last reorder
  std::vector<std::int32_t> index_of_id;   // scratch of refresh_owner_indices: id -> index

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  void push_back(double x, double y, Kind kind, Wall wall, std::int64_t owner_id, double nx,
                 double ny);
  /// Applies `order` (new index -> old index) to every field, then refreshes `owner`.
  void reorder(const std::vector<std::int32_t>& order);
  /// Recomputes `owner` and `partner` (indices) from `owner_id` and `partner_id` (permanent
  /// labels); -1 where the particle is not in this store (both always are for a dummy, see
  /// parallel/domain_decomposition.hpp).
  void refresh_owner_indices();
  std::size_t count(Kind k) const;
  std::size_t held_bytes() const;  // memory of the arrays (capacity)
};

}  // namespace isph
