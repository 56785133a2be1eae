// Recirculation length Lr: where the time-averaged centreline velocity u(x, 0) behind the body
// turns positive again, measured from the rear face, over D. The sampled profile is smoothed by
// a least-squares cubic B-spline fit (GSL) and the root of the fit is bracketed and refined;
// its uncertainty is the fit's standard error at the root over the slope there.
#pragma once
#include <vector>

namespace isph::post {

struct RecirculationFit {
  bool reversed_flow = false;  // false: u >= 0 right behind the body, no recirculation
  bool found = false;          // the fitted profile turns positive inside the fitted range
  double root_x = 0, root_sigma = 0;  // [length]
  double length_over_d = 0, length_sigma_over_d = 0;
  double residual_rms = 0;     // of the fit
  int breakpoints = 0;
  std::vector<double> x, u, u_fit, u_fit_sigma;  // the fitted points and the fit at them
};

/// Fits u(x) for x in [x_rear, x_rear + fit_length] (NaN samples skipped) with cubic B-splines
/// on uniform breakpoints about every `points_per_interval` samples.
RecirculationFit fit_recirculation(const std::vector<double>& x, const std::vector<double>& u,
                                   double x_rear, double diameter, double fit_length,
                                   int points_per_interval = 6);

}  // namespace isph::post
