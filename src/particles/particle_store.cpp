#include "particles/particle_store.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "util/memory.hpp"

namespace isph {

namespace {
template <class T>
void permute(std::vector<T>& field, const std::vector<std::int32_t>& order) {
  // A field of one value (h, V and m on a uniform set) is its own permutation; the scan stops
  // at the first difference otherwise.
  if (std::adjacent_find(field.begin(), field.end(), std::not_equal_to<T>()) == field.end()) return;
  std::vector<T> sorted(field.size());
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = field[order[i]];
  field.swap(sorted);
}
}  // namespace

void ParticleStore::resize(std::size_t n) {
#define ISPH_PARTICLE_FIELD(type, name, initial, mpi, restart, snapshot, units, meaning) \
  name.resize(n, initial);
#include "particles/particle_fields.def"
#undef ISPH_PARTICLE_FIELD
  owner.resize(n, -1);
  partner.resize(n, -1);
}

std::size_t ParticleStore::push_back() {
  const std::size_t n = size();
  resize(n + 1);
  id[n] = static_cast<std::int64_t>(n);
  return n;
}

void ParticleStore::push_back(double px, double py, Kind k, Wall w, std::int64_t owner_label,
                              double nx, double ny) {
  const std::size_t a = push_back();
  x[a] = px; y[a] = py; kind[a] = k; wall[a] = w; owner_id[a] = owner_label;
  normal_x[a] = nx; normal_y[a] = ny;
}

void ParticleStore::append_copy(const ParticleStore& from, std::size_t a) {
  for_each_field_pair(*this, from, [&](const FieldInfo&, auto& to_field, const auto& from_field) {
    to_field.push_back(from_field[a]);
  });
  owner.push_back(-1);
  partner.push_back(-1);
}

void ParticleStore::reorder(const std::vector<std::int32_t>& order) {
  if (order.size() != size()) throw std::logic_error("reorder: permutation of the wrong size");
  for_each_field([&](const FieldInfo&, auto& field) { permute(field, order); });
  refresh_owner_indices();
}

void ParticleStore::compact(const std::vector<char>& keep) {
  for_each_field([&](const FieldInfo&, auto& field) {
    std::size_t out = 0;
    for (std::size_t a = 0; a < field.size(); ++a)
      if (keep[a]) field[out++] = field[a];
    field.resize(out);
  });
  owner.resize(size());
  partner.resize(size());
}

void ParticleStore::refresh_owner_indices() {
  // Ids are 0..N-1 over all ranks; a rank holds a subset.
  std::int64_t largest = -1;
  for (std::size_t i = 0; i < size(); ++i) {
    if (id[i] < 0) throw std::logic_error("particle ids must be non-negative");
    largest = std::max(largest, id[i]);
  }
  index_of_id.assign(largest + 1, -1);
  for (std::size_t i = 0; i < size(); ++i) index_of_id[id[i]] = static_cast<std::int32_t>(i);
  auto index = [&](std::int64_t label) { return label < 0 || label > largest ? -1 : index_of_id[label]; };
  owner.resize(size());
  partner.resize(size());
  for (std::size_t i = 0; i < size(); ++i) {
    owner[i] = index(owner_id[i]);
    partner[i] = index(partner_id[i]);
  }
}

std::size_t ParticleStore::held_bytes() const {
  std::size_t bytes = isph::held_bytes(owner, partner, index_of_id);
  for_each_field([&](const FieldInfo&, const auto& field) { bytes += isph::held_bytes(field); });
  return bytes;
}

std::size_t ParticleStore::count(Kind k) const {
  std::size_t n = 0;
  for (Kind c : kind) n += c == k;
  return n;
}

int ParticleStore::mpi_record_length() {
  int n = 0;
#define ISPH_PARTICLE_FIELD(type, name, initial, mpi, restart, snapshot, units, meaning) n += (mpi) ? 1 : 0;
#include "particles/particle_fields.def"
#undef ISPH_PARTICLE_FIELD
  return n;
}

}  // namespace isph
