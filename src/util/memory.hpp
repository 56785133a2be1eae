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
