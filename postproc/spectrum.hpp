// Amplitude spectrum of a force coefficient over its stationary window (FFTW), for the
// Strouhal number St = f D / U0 of the lift (paper section 4.2).
#pragma once
#include <vector>

namespace isph::post {

struct Spectrum {
  std::vector<double> frequency, amplitude;  // one-sided, frequency in 1/time
  double peak_frequency = 0;   // located to a fraction of a bin (Gaussian interpolation)
  double peak_amplitude = 0;
  double resolution = 0;       // 1 / window length: the bin width before zero padding
  double duration = 0;
  int samples = 0;             // uniform samples in the window
};

/// The record y(t) on [t0, t1] resampled to uniform time (linear interpolation; dt may vary),
/// detrended by a least-squares line, Hann-windowed and zero-padded `pad` times (rounded up to
/// a power of two) before the FFT. The peak is the largest bin above `min_frequency`, refined
/// by a parabola through the logarithms of the three bins around it (exact for the Gaussian
/// main lobe of a Hann-windowed sinusoid, to a small fraction of the padded bin).
Spectrum amplitude_spectrum(const std::vector<double>& t, const std::vector<double>& y, double t0,
                            double t1, int pad = 8, double min_frequency = 0);

}  // namespace isph::post
