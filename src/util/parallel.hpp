// Reductions whose result does not depend on the number of OpenMP threads, so a run gives the
// same bits on 1 or 2 threads and a restarted run matches an uninterrupted one.
#pragma once
#include <cstddef>
#include <vector>

namespace isph {

/// sum_{i < n} term(i), summed in fixed blocks then combined in block order.
template <class Term>
double deterministic_sum(std::size_t n, Term&& term) {
  constexpr std::size_t block = 4096;
  const std::size_t blocks = (n + block - 1) / block;
  std::vector<double> partial(blocks, 0.0);
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < blocks; ++k) {
    double s = 0;
    const std::size_t end = (k + 1) * block < n ? (k + 1) * block : n;
    for (std::size_t i = k * block; i < end; ++i) s += term(i);
    partial[k] = s;
  }
  double total = 0;
  for (double s : partial) total += s;
  return total;
}

}  // namespace isph
