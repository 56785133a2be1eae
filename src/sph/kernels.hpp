// SPH kernels W(r, h) = h^-2 f(r/h) in 2-D (paper Eq. 2, after Morris et al. 1997), with
//   quintic spline (Morris et al. 1997; support 3h), cubic spline (Monaghan & Lattanzio 1985;
//   support 2h) and Wendland C2 (Wendland 1995; support 2h).
// Each kernel is a small struct; the solver picks one at a single dispatch point
// (`Kernel::visit`) so the pair loop is compiled once per kernel with no branch inside.
#pragma once
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "input/parameters.hpp"
#include "particles/cell_list.hpp"

namespace isph {

struct QuinticSpline {
  static constexpr double support = 3.0;  // in units of h
  static constexpr double sigma = 7.0 / (478.0 * M_PI);
  static double f(double q) {
    const double a = std::max(3 - q, 0.0), b = std::max(2 - q, 0.0), c = std::max(1 - q, 0.0);
    const double a2 = a * a, b2 = b * b, c2 = c * c;
    return sigma * (a2 * a2 * a - 6 * b2 * b2 * b + 15 * c2 * c2 * c);
  }
  /// f'(q) / q, finite at q = 0.
  static double df_over_q(double q) {
    const double a = std::max(3 - q, 0.0), b = std::max(2 - q, 0.0), c = std::max(1 - q, 0.0);
    const double a2 = a * a, b2 = b * b, c2 = c * c;
    return -5 * sigma * (a2 * a2 - 6 * b2 * b2 + 15 * c2 * c2) / q;
  }
};

struct CubicSpline {
  static constexpr double support = 2.0;
  static constexpr double sigma = 10.0 / (7.0 * M_PI);
  static double f(double q) {
    if (q < 1) return sigma * (1 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2) {
      const double t = 2 - q;
      return sigma * 0.25 * t * t * t;
    }
    return 0;
  }
  static double df_over_q(double q) {
    if (q < 1) return sigma * (-3 + 2.25 * q);
    if (q < 2) {
      const double t = 2 - q;
      return -sigma * 0.75 * t * t / q;
    }
    return 0;
  }
};

struct WendlandC2 {
  static constexpr double support = 2.0;
  static constexpr double sigma = 7.0 / (4.0 * M_PI);
  static double f(double q) {
    if (q >= 2) return 0;
    const double t = 1 - 0.5 * q;
    return sigma * t * t * t * t * (2 * q + 1);
  }
  static double df_over_q(double q) {
    if (q >= 2) return 0;
    const double t = 1 - 0.5 * q;
    return -5 * sigma * t * t * t;
  }
};

/// A kernel bound to a smoothing length, for evaluation outside the hot loops.
template <class K>
struct ScaledKernel {
  using kernel_type = K;
  double h;
  double radius() const { return K::support * h; }
  double W(double r) const { return K::f(r / h) / (h * h); }
  /// (1/r) dW/dr, so that grad_a W_ab = r_ab * F(r).
  double F(double r) const { return K::df_over_q(r / h) / (h * h * h * h); }
};

/// The run's kernel, chosen once from scheme.kernel: its support and the dispatch of the pair
/// loops, which are compiled once per kernel with no branch inside.
class Kernel {
public:
  explicit Kernel(KernelType type) : type_(type) {}
  KernelType type() const { return type_; }
  double support_over_h() const { return kernel_support_over_h(type_); }
  /// Calls `body(ScaledKernel<K>{h})` with the chosen kernel K.
  template <class Body>
  decltype(auto) visit(double h, Body&& body) const {
    switch (type_) {
      case KernelType::cubic: return body(ScaledKernel<CubicSpline>{h});
      case KernelType::wendland2: return body(ScaledKernel<WendlandC2>{h});
      case KernelType::quintic: break;
    }
    return body(ScaledKernel<QuinticSpline>{h});
  }
  /// W(r, h).
  double W(double r, double h) const {
    return visit(h, [&](auto k) { return k.W(r); });
  }

private:
  KernelType type_;
};

/// list.F (and, with `values`, list.W) for one h: flat loops over the pairs, which the compiler
/// vectorises (kept out of the visitor's lambda, where it does not).
template <class K>
void fill_uniform_kernel_gradients(const ScaledKernel<K>& kernel, NeighbourList& list, bool values) {
  const std::size_t pairs = list.index.size();
  const double* r2 = list.r2.data();
  double* F = list.F.data();
#pragma omp parallel for simd schedule(static)
  for (std::size_t k = 0; k < pairs; ++k) F[k] = kernel.F(std::sqrt(r2[k]));
  if (!values) return;
  double* W = list.W.data();
#pragma omp parallel for simd schedule(static)
  for (std::size_t k = 0; k < pairs; ++k) W[k] = kernel.W(std::sqrt(r2[k]));
}

/// Fills list.F = (1/r) dW/dr at h_ab for every pair (Eq. 2 differentiated) and, with `values`,
/// list.W = W(r, h_ab) (else list.W is left empty).
template <class K>
void fill_kernel_gradients(const ScaledKernel<K>&, const std::vector<double>& h_field, NeighbourList& list,
                           bool values = false) {
  const std::size_t rows = list.rows();
  if (values)
    list.W.resize(list.F.size());
  else
    list.W.clear();
  visit_values(h_field, [&](auto h) {
    if constexpr (std::is_same_v<decltype(h), UniformValue>) {
      fill_uniform_kernel_gradients(ScaledKernel<K>{h[0]}, list, values);
    } else {
      // ScaledKernel<K>{h_ab}.F(r) with one division a pair (1 / h_ab) instead of two.
#pragma omp parallel for schedule(static)
      for (std::size_t a = 0; a < rows; ++a)
        for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
          const double inv_h = 1.0 / pair_smoothing_length(h[a], h[list.index[k]]), inv_h2 = inv_h * inv_h;
          const double q = std::sqrt(list.r2[k]) * inv_h;
          list.F[k] = K::df_over_q(q) * (inv_h2 * inv_h2);
          if (values) list.W[k] = K::f(q) * inv_h2;
        }
    }
  });
}

}  // namespace isph
