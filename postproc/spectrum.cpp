#include "spectrum.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace isph::post {

Spectrum amplitude_spectrum(const std::vector<double>& t, const std::vector<double>& y, double t0,
                            double t1, int pad, double min_frequency) {
  std::vector<double> ts, ys;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t0 && t[i] <= t1) {
      ts.push_back(t[i]);
      ys.push_back(y[i]);
    }
  if (ts.size() < 16) throw std::runtime_error("spectrum: fewer than 16 samples in the window");
  Spectrum s;
  s.duration = ts.back() - ts.front();
  // Uniform resampling at the mean sampling interval.
  const int n = static_cast<int>(ts.size());
  const double dt = s.duration / (n - 1);
  std::vector<double> uniform(n);
  std::size_t j = 0;
  for (int i = 0; i < n; ++i) {
    const double ti = ts.front() + i * dt;
    while (j + 2 < ts.size() && ts[j + 1] < ti) ++j;
    const double w = std::clamp((ti - ts[j]) / (ts[j + 1] - ts[j]), 0.0, 1.0);
    uniform[i] = (1 - w) * ys[j] + w * ys[j + 1];
  }
  // Remove the least-squares line (mean and drift), then the Hann window.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) {
    sx += i; sy += uniform[i]; sxx += double(i) * i; sxy += i * uniform[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), intercept = (sy - slope * sx) / n;
  int padded = 1;
  while (padded < pad * n) padded <<= 1;
  double* in = fftw_alloc_real(padded);
  fftw_complex* out = fftw_alloc_complex(padded / 2 + 1);
  double window_sum = 0;
  for (int i = 0; i < padded; ++i) in[i] = 0;
  for (int i = 0; i < n; ++i) {
    const double hann = 0.5 * (1 - std::cos(2 * M_PI * i / (n - 1)));
    window_sum += hann;
    in[i] = (uniform[i] - intercept - slope * i) * hann;
  }
  fftw_plan plan = fftw_plan_dft_r2c_1d(padded, in, out, FFTW_ESTIMATE);
  fftw_execute(plan);
  const int bins = padded / 2 + 1;
  s.frequency.resize(bins);
  s.amplitude.resize(bins);
  for (int k = 0; k < bins; ++k) {
    s.frequency[k] = k / (padded * dt);
    // Scaled so that a sinusoid of amplitude A shows a peak of about A.
    s.amplitude[k] = 2 * std::hypot(out[k][0], out[k][1]) / window_sum;
  }
  fftw_destroy_plan(plan);
  fftw_free(in);
  fftw_free(out);
  s.samples = n;
  s.resolution = 1 / s.duration;
  int peak = -1;
  for (int k = 1; k < bins - 1; ++k)
    if (s.frequency[k] >= min_frequency && (peak < 0 || s.amplitude[k] > s.amplitude[peak])) peak = k;
  if (peak < 1) return s;
  const double a = std::log(std::max(s.amplitude[peak - 1], 1e-300));
  const double b = std::log(std::max(s.amplitude[peak], 1e-300));
  const double c = std::log(std::max(s.amplitude[peak + 1], 1e-300));
  const double denominator = a - 2 * b + c;
  const double shift = denominator < 0 ? std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5) : 0.0;
  s.peak_frequency = (peak + shift) / (padded * dt);
  s.peak_amplitude = std::exp(b - 0.25 * (a - c) * shift);
  return s;
}

double peak_variance_share(const Spectrum& s, double rms) {
  return rms > 0 ? 0.5 * s.peak_amplitude * s.peak_amplitude / (rms * rms) : 0.0;
}

bool oscillates(const Spectrum& s, double rms, double min_rms, double min_share) {
  return s.peak_amplitude / std::sqrt(2.0) > min_rms && s.peak_frequency * s.duration >= 3 &&
         peak_variance_share(s, rms) >= min_share;
}

std::vector<ForceWindow> force_windows(const std::vector<double>& t, const std::vector<double>& cd,
                                       const std::vector<double>& cl, double t0, double t_end,
                                       double length, int pad) {
  std::vector<ForceWindow> windows;
  if (t.empty() || !(length > 0)) return windows;
  for (double a = t0; a + length <= t_end + 1e-9 * length; a += length) {
    if (a < t.front() - 1e-9 * length) continue;
    ForceWindow w;
    w.t0 = a;
    w.t1 = a + length;
    w.cd = window_stats(t, cd, w.t0, w.t1);
    w.cl = window_stats(t, cl, w.t0, w.t1);
    w.lift_frequency = std::nan("");
    try {
      // The same lower cut as the whole-window spectrum (1.5 / duration) keeps the trend out.
      const double f = amplitude_spectrum(t, cl, w.t0, w.t1, pad, 1.5 / length).peak_frequency;
      if (f * length >= 3) w.lift_frequency = f;
    } catch (const std::runtime_error&) {
    }
    windows.push_back(w);
  }
  return windows;
}

}  // namespace isph::post
