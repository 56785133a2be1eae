#include "particles/particle_store.hpp"

#include <algorithm>
#include <stdexcept>

#include "util/memory.hpp"

namespace isph {

void ParticleStore::resize(std::size_t n) {
  x.resize(n); y.resize(n); u.resize(n); v.resize(n); p.resize(n);
  kind.resize(n); wall.resize(n); id.resize(n); owner_id.resize(n);
  normal_x.resize(n); normal_y.resize(n); owner.resize(n);
  partner_id.resize(n, -1); owner_weight.resize(n, 1.0); partner.resize(n, -1);
}

void ParticleStore::push_back(double px, double py, Kind k, Wall w, std::int64_t owner_label,
                              double nx, double ny) {
  const auto n = static_cast<std::int64_t>(size());
  x.push_back(px); y.push_back(py); u.push_back(0); v.push_back(0); p.push_back(0);
  kind.push_back(k); wall.push_back(w); id.push_back(n); owner_id.push_back(owner_label);
  normal_x.push_back(nx); normal_y.push_back(ny); owner.push_back(-1);
  partner_id.push_back(-1); owner_weight.push_back(1.0); partner.push_back(-1);
}

namespace {
template <class T>
void permute(std::vector<T>& field, const std::vector<std::int32_t>& order) {
  std::vector<T> sorted(field.size());
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = field[order[i]];
  field.swap(sorted);
}
}  // namespace

void ParticleStore::reorder(const std::vector<std::int32_t>& order) {
  if (order.size() != size()) throw std::logic_error("reorder: permutation of the wrong size");
  permute(x, order); permute(y, order); permute(u, order); permute(v, order); permute(p, order);
  permute(kind, order); permute(wall, order); permute(id, order); permute(owner_id, order);
  permute(normal_x, order); permute(normal_y, order);
  permute(partner_id, order); permute(owner_weight, order);
  refresh_owner_indices();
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
  return isph::held_bytes(x, y, u, v, p, normal_x, normal_y, id, owner_id) +
         isph::held_bytes(partner_id, owner_weight, partner) +
         isph::held_bytes(kind, wall, owner, index_of_id);
}

std::size_t ParticleStore::count(Kind k) const {
  std::size_t n = 0;
  for (Kind c : kind) n += c == k;
  return n;
}

}  // namespace isph
