// Bytes held by std::vectors (their capacity), for the memory report of a run's summary.
#pragma once
#include <cstddef>
#include <vector>

namespace isph {

template <class... T>
std::size_t held_bytes(const std::vector<T>&... v) {
  return (std::size_t{0} + ... + (v.capacity() * sizeof(T)));
}

}  // namespace isph

namespace isph {

/// Resizes `v` to n elements; when it must grow, to n plus 1/16 of headroom rather than the
/// library's doubling, so that per-pair arrays whose length drifts by a few per cent from step
/// to step neither reallocate every step nor hold twice the memory they need.
template <class T>
void resize_with_headroom(std::vector<T>& v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T> grown;
    grown.reserve(n + n / 16);
    grown.assign(v.begin(), v.end());
    v.swap(grown);
  }
  v.resize(n);
}

}  // namespace isph
