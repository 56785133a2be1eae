// Steady-state stop: compares the means of two successive windows of `window` time units.
// Instantaneous SPH forces are noisy from step to step, so the test is on window means, not on
// the raw signal. Steady when, for the last two windows,
//   |dCd| <= tol |Cd|, |dCl| <= tol max(|Cd|, 1), |dU_b| <= tol U0, |dF_e| <= tol |F_e|.
#pragma once
#include <string>
#include <vector>

namespace isph {

struct SteadySample {
  double t, cd, cl, bulk, body_force;
};

class SteadyStateDetector {
public:
  SteadyStateDetector(double window, double tolerance, double t_min, double bulk_scale)
      : window_(window), tolerance_(tolerance), t_min_(t_min), bulk_scale_(bulk_scale) {}
  void add(const SteadySample& s);
  /// True once the last two windows agree; `reason` then says by how much.
  bool steady(std::string* reason = nullptr) const;
  /// Means over the latest window (the values a steady run reports).
  SteadySample latest_window_mean() const;
  const std::vector<SteadySample>& samples() const { return samples_; }
  void restore(std::vector<SteadySample> samples) { samples_ = std::move(samples); }

private:
  SteadySample mean_between(double t0, double t1) const;
  double window_, tolerance_, t_min_, bulk_scale_;
  std::vector<SteadySample> samples_;  // the last two windows
};

}  // namespace isph
