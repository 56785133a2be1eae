#include "recirculation.hpp"

#include <gsl/gsl_bspline.h>
#include <gsl/gsl_multifit.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace isph::post {

namespace {
// A cubic B-spline fit u(x) = sum_i c_i B_i(x) with its covariance.
class SplineFit {
public:
  SplineFit(const std::vector<double>& x, const std::vector<double>& y, int breaks) {
    const std::size_t n = x.size();
    work_ = gsl_bspline_alloc(4, breaks);
    gsl_bspline_knots_uniform(x.front(), x.back(), work_);
    const std::size_t p = gsl_bspline_ncoeffs(work_);
    if (n <= p) throw std::runtime_error("recirculation fit: fewer samples than spline coefficients");
    basis_ = gsl_vector_alloc(p);
    derivatives_ = gsl_matrix_alloc(p, 2);
    coefficients_ = gsl_vector_alloc(p);
    covariance_ = gsl_matrix_alloc(p, p);
    gsl_matrix* X = gsl_matrix_alloc(n, p);
    gsl_vector* Y = gsl_vector_alloc(n);
    for (std::size_t i = 0; i < n; ++i) {
      gsl_bspline_eval(x[i], basis_, work_);
      for (std::size_t j = 0; j < p; ++j) gsl_matrix_set(X, i, j, gsl_vector_get(basis_, j));
      gsl_vector_set(Y, i, y[i]);
    }
    gsl_multifit_linear_workspace* fit = gsl_multifit_linear_alloc(n, p);
    double chisq = 0;
    gsl_multifit_linear(X, Y, coefficients_, covariance_, &chisq, fit);
    residual_rms_ = std::sqrt(chisq / static_cast<double>(n));
    gsl_multifit_linear_free(fit);
    gsl_matrix_free(X);
    gsl_vector_free(Y);
  }
  ~SplineFit() {
    gsl_bspline_free(work_);
    gsl_vector_free(basis_);
    gsl_matrix_free(derivatives_);
    gsl_vector_free(coefficients_);
    gsl_matrix_free(covariance_);
  }
  SplineFit(const SplineFit&) = delete;
  SplineFit& operator=(const SplineFit&) = delete;

  /// Value and its standard error at x.
  std::pair<double, double> value(double x) const {
    gsl_bspline_eval(x, basis_, work_);
    double y = 0, sigma = 0;
    gsl_multifit_linear_est(basis_, coefficients_, covariance_, &y, &sigma);
    return {y, sigma};
  }
  double slope(double x) const {
    gsl_bspline_deriv_eval(x, 1, derivatives_, work_);
    double d = 0;
    for (std::size_t j = 0; j < coefficients_->size; ++j)
      d += gsl_matrix_get(derivatives_, j, 1) * gsl_vector_get(coefficients_, j);
    return d;
  }
  double residual_rms() const { return residual_rms_; }

private:
  gsl_bspline_workspace* work_;
  gsl_vector *basis_, *coefficients_;
  gsl_matrix *derivatives_, *covariance_;
  double residual_rms_ = 0;
};
}  // namespace

RecirculationFit fit_recirculation(const std::vector<double>& x, const std::vector<double>& u,
                                   double x_rear, double diameter, double fit_length,
                                   int points_per_interval) {
  RecirculationFit r;
  for (std::size_t i = 0; i < x.size() && i < u.size(); ++i)
    if (x[i] >= x_rear && x[i] <= x_rear + fit_length && std::isfinite(u[i])) {
      r.x.push_back(x[i]);
      r.u.push_back(u[i]);
    }
  if (r.x.size() < 8) throw std::runtime_error("recirculation fit: fewer than 8 centreline samples behind the body");
  r.breakpoints = std::max(3, static_cast<int>(r.x.size()) / points_per_interval + 1);
  const SplineFit fit(r.x, r.u, r.breakpoints);
  r.residual_rms = fit.residual_rms();
  for (double xi : r.x) {
    const auto [y, sigma] = fit.value(xi);
    r.u_fit.push_back(y);
    r.u_fit_sigma.push_back(sigma);
  }
  // Reverse flow: the fit is negative somewhere in the first part of the wake; the root is the
  // first crossing from negative to positive after the most negative point.
  const std::size_t fine = 200 * r.x.size();
  const double a = r.x.front(), b = r.x.back(), h = (b - a) / static_cast<double>(fine);
  std::size_t lowest = 0;
  double lowest_value = INFINITY;
  for (std::size_t i = 0; i <= fine; ++i) {
    const double v = fit.value(a + i * h).first;
    if (v < lowest_value) {
      lowest_value = v;
      lowest = i;
    }
    if (v >= 0 && lowest_value < 0) break;  // past the first negative region
  }
  if (!(lowest_value < 0)) return r;
  r.reversed_flow = true;
  for (std::size_t i = lowest; i < fine; ++i) {
    double lo = a + i * h, hi = lo + h;
    if (fit.value(hi).first < 0) continue;
    for (int it = 0; it < 60; ++it) {  // bisection of the bracket [lo, hi]
      const double mid = 0.5 * (lo + hi);
      (fit.value(mid).first < 0 ? lo : hi) = mid;
    }
    r.found = true;
    r.root_x = 0.5 * (lo + hi);
    const double slope = fit.slope(r.root_x);
    r.root_sigma = fit.value(r.root_x).second / std::max(std::fabs(slope), 1e-300);
    r.length_over_d = (r.root_x - x_rear) / diameter;
    r.length_sigma_over_d = r.root_sigma / diameter;
    break;
  }
  return r;
}

}  // namespace isph::post
