// Structure-of-arrays particle store. Wall particles (edge and dummy) sit in the same arrays as
// the fluid so neighbour loops see one contiguous set; `reorder` applies a permutation to every
// field so particles that are close in space are close in memory. The fields are declared once,
// in particles/particle_fields.def; everything that copies, sends or stores particles walks that
// list through `for_each_field`.
#pragma once
#include <cstdint>
#include <string_view>
#include <vector>

namespace isph {

enum class Kind : std::int8_t { fluid = 0, edge = 1, dummy = 2 };

/// Which wall a wall particle belongs to (fluid: none).
enum class Wall : std::int8_t { none = 0, bottom_plate = 1, top_plate = 2, body = 3 };

/// What the declaration says of one field.
struct FieldInfo {
  std::string_view name;
  bool in_mpi_records, in_restart, in_snapshots;
  std::string_view units, meaning;
};

struct ParticleStore {
#define ISPH_PARTICLE_FIELD(type, name, initial, mpi, restart, snapshot, units, meaning) \
  std::vector<type> name;
#include "particles/particle_fields.def"
#undef ISPH_PARTICLE_FIELD

  // Derived indices (not fields: refresh_owner_indices recomputes them from the labels).
  std::vector<std::int32_t> owner;         // index of owner_id after the last reorder
  std::vector<std::int32_t> partner;       // index of partner_id after the last reorder
  std::vector<std::int32_t> index_of_id;   // scratch of refresh_owner_indices: id -> index

  /// Calls f(info, field) for every declared field, in declaration order.
  template <class F>
  void for_each_field(F&& f) {
#define ISPH_PARTICLE_FIELD(type, name, initial, mpi, restart, snapshot, units, meaning) \
  f(FieldInfo{#name, mpi, restart, snapshot, units, meaning}, name);
#include "particles/particle_fields.def"
#undef ISPH_PARTICLE_FIELD
  }
  template <class F>
  void for_each_field(F&& f) const {
#define ISPH_PARTICLE_FIELD(type, name, initial, mpi, restart, snapshot, units, meaning) \
  f(FieldInfo{#name, mpi, restart, snapshot, units, meaning}, name);
#include "particles/particle_fields.def"
#undef ISPH_PARTICLE_FIELD
  }
  /// The same for two stores at once (fields of the same name side by side).
  template <class F>
  static void for_each_field_pair(ParticleStore& to, const ParticleStore& from, F&& f) {
#define ISPH_PARTICLE_FIELD(type, name, initial, mpi, restart, snapshot, units, meaning) \
  f(FieldInfo{#name, mpi, restart, snapshot, units, meaning}, to.name, from.name);
#include "particles/particle_fields.def"
#undef ISPH_PARTICLE_FIELD
  }

  std::size_t size() const { return x.size(); }
  /// Resizes every field; new entries take the field's initial value.
  void resize(std::size_t n);
  /// Appends a particle with every field at its initial value and id = its index; returns it.
  std::size_t push_back();
  void push_back(double x, double y, Kind kind, Wall wall, std::int64_t owner_id, double nx,
                 double ny);
  /// Copies particle `a` of `from` to the end of this store.
  void append_copy(const ParticleStore& from, std::size_t a);
  /// Applies `order` (new index -> old index) to every field, then refreshes `owner`.
  void reorder(const std::vector<std::int32_t>& order);
  /// Keeps the particles with keep[a] != 0, in order.
  void compact(const std::vector<char>& keep);
  /// Recomputes `owner` and `partner` (indices) from `owner_id` and `partner_id` (permanent
  /// labels); -1 where the particle is not in this store (both always are for a dummy, see
  /// parallel/domain_decomposition.hpp).
  void refresh_owner_indices();
  std::size_t count(Kind k) const;
  std::size_t held_bytes() const;  // memory of the arrays (capacity)
  /// Number of fields in an MPI record (each travels as one double).
  static int mpi_record_length();
};

}  // namespace isph
