// isph-forces RUN_DIR [--transient T] [--window-end T1] [--pad N] [--windows W] [--out DIR]
// Force statistics and spectra of a run: mean, rms fluctuation and peak-to-peak of Cd and Cl
// (with the pressure / viscous split) after the start-up transient, the Strouhal number of the
// lift St = f D / U0 and the drag frequency beside it. The transient is the steady window's
// start for a run that stopped steady, the value given with --transient, or detected
// (time_series.hpp). --window-end T1 reads forces.csv only up to t = T1, as if the run had
// ended there: the statistics of a long run over the window of a shorter one that restarted
// from its state (studies/scheme_screen), compared over the same time. Writes
// OUT/force_stats.txt (key = value) and OUT/spectrum.csv, OUT the run's folder unless --out
// names another (made if missing; a window's statistics then leave the run's own in place);
// with --windows W also OUT/force_windows.csv: the same statistics over each consecutive
// window of W time units after the transient, to show whether they drift over a long run.
// lift_oscillates is yes (St measured), no (no shedding peak: St is not defined) or too_short
// (a peak, but fewer than min_periods_for_st periods of it in the window); st is NaN unless
// yes, and lift_peak_st is the spectral peak either way. Cycle by cycle (time_series.hpp,
// lift_cycles), where the lift oscillates, the lift's cycles in the window go to RUN_DIR/force_cycles.csv (period, St,
// amplitude, mean drag of each), their number, mean St (cycles over their duration) and the
// range of St and amplitude to force_stats.txt.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <filesystem>

#include "input/parameters.hpp"
#include "io/atomic_file.hpp"
#include "spectrum.hpp"
#include "time_series.hpp"

using namespace isph::post;

namespace {
// Periods of the lift's peak the window must hold for its frequency to count as St.
constexpr double min_periods = 5;

// force_windows.csv: one row per window (spectrum.hpp, force_windows), St = f D / U0.
std::string window_table(const std::vector<double>& t, const Table& forces, double t0, double t_end,
                         double length, int pad, double strouhal_scale) {
  std::ostringstream csv;
  csv << std::setprecision(8) << "window_start,window_end,cd_mean,cd_rms,cl_mean,cl_rms,st\n";
  for (const ForceWindow& w : force_windows(t, forces.at("cd"), forces.at("cl"), t0, t_end, length, pad))
    csv << w.t0 << ',' << w.t1 << ',' << w.cd.mean << ',' << w.cd.rms << ',' << w.cl.mean << ','
        << w.cl.rms << ',' << w.lift_frequency * strouhal_scale << '\n';
  return csv.str();
}

// The number after an option, all of it a finite number; exits 2 naming the option otherwise.
double option_number(const std::string& option, const char* text) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value)) {
    std::cerr << "isph-forces: " << option << " takes a number, not '" << text << "'\n";
    std::exit(2);
  }
  return value;
}

// Drops the rows after t = t_end from every column.
void truncate_after(Table& forces, double t_end) {
  const auto& t = forces.at("t");
  const std::size_t keep = std::upper_bound(t.begin(), t.end(), t_end) - t.begin();
  for (auto& column : forces.columns) column.second.resize(keep);
}

constexpr const char* usage =
    "usage: isph-forces RUN_DIR [--transient T] [--window-end T1] [--pad N] [--windows W] [--out DIR]\n";
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]).rfind("-", 0) == 0) {
    std::cerr << usage;
    return 2;
  }
  const std::string dir = argv[1];
  double transient = -1, window_end = NAN;
  int pad = 8;
  double window_length = 0;
  std::string out_dir = dir;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--transient" && i + 1 < argc) {
      transient = option_number(a, argv[++i]);
      if (transient < 0) {
        std::cerr << "isph-forces: --transient needs a time of 0 or more, got '" << argv[i] << "'\n";
        return 2;
      }
    }
    else if (a == "--window-end" && i + 1 < argc) window_end = option_number(a, argv[++i]);
    else if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
    else if (a == "--pad" && i + 1 < argc) pad = std::max(1, static_cast<int>(option_number(a, argv[++i])));
    else if (a == "--windows" && i + 1 < argc) {
      window_length = option_number(a, argv[++i]);
      if (!(window_length > 0)) {
        std::cerr << "isph-forces: --windows needs a positive length, got '" << argv[i] << "'\n";
        return 2;
      }
    }
    else {
      std::cerr << "isph-forces: unknown argument '" << a << "'\n" << usage;
      return 2;
    }
  }
  try {
    const isph::Parameters p = isph::load_run_parameters(dir);
    Table forces = read_csv(dir + "/forces.csv");
    const auto summary = read_key_values(dir + "/summary.txt");
    require_increasing(forces, "t");
    const bool window_cut = !std::isnan(window_end);
    if (window_cut) {
      const auto& t_all = forces.at("t");
      if (window_end > t_all.back())
        throw std::runtime_error("--window-end " + std::to_string(window_end) + " lies after " + dir +
                                 "/forces.csv's last row, t = " + std::to_string(t_all.back()));
      if (transient >= 0 && window_end <= transient)
        throw std::runtime_error("--window-end " + std::to_string(window_end) + " is not after --transient " +
                                 std::to_string(transient));
      truncate_after(forces, window_end);
    }
    const auto& t = forces.at("t");
    if (t.size() < 16) throw std::runtime_error(dir + "/forces.csv: fewer than 16 rows" + (window_cut ? " up to --window-end" : ""));
    const double t_end = t.back();
    std::string transient_from = "command line";
    if (transient < 0) {
      auto end = summary.find("end");
      // A steady stop's window is the run's last; it says nothing of a window cut short.
      if (end != summary.end() && end->second == "steady" && !window_cut) {
        transient = t_end - p.steady.window;
        transient_from = "steady window";
      } else {
        transient = detect_transient_end(t, forces.at("cd"), forces.at("cl"));
        transient_from = "detected";
      }
    }
    const double U0 = p.physics.bulk_velocity, D = p.geometry.diameter;
    std::ostringstream out;
    out << std::setprecision(8);
    out << "transient_end = " << transient << "\ntransient_from = " << transient_from
        << "\nwindow_start = " << transient << "\nwindow_end = " << t_end
        << "\nwindow_end_from = " << (window_cut ? "command line" : "last row");
    for (const char* name : {"cd", "cl", "cd_p", "cd_v", "cl_p", "cl_v", "cd_surface", "cl_surface"}) {
      if (!forces.columns.count(name)) continue;  // the true-surface force: runs with a body, from its build on
      const WindowStats s = window_stats(t, forces.at(name), transient, t_end);
      out << "\n" << name << "_mean = " << s.mean << "\n" << name << "_rms = " << s.rms << "\n"
          << name << "_peak_to_peak = " << s.peak_to_peak;
    }
    const WindowStats cl = window_stats(t, forces.at("cl"), transient, t_end);
    // Cycle by cycle, where the lift oscillates: how much the shedding period and the lift
    // amplitude vary over the window.
    std::vector<LiftCycle> cycles;
    std::filesystem::create_directories(out_dir);
    try {
      const double duration = t_end - transient;
      const Spectrum lift = amplitude_spectrum(t, forces.at("cl"), transient, t_end, pad, 1.5 / duration);
      // A peak that repeats only a few times in the window (a run that ended in its start-up
      // transient) is no shedding frequency yet: reported as too_short, not as St.
      const double periods = duration * lift.peak_frequency;
      const char* verdict = !oscillates(lift, cl.rms) ? "no" : periods < min_periods ? "too_short" : "yes";
      out << "\nlift_oscillates = " << verdict << "\nlift_periods_in_window = " << periods
          << "\nmin_periods_for_st = " << min_periods
          << "\ncl_peak_variance_share = " << peak_variance_share(lift, cl.rms);
      if (verdict != std::string("no")) cycles = lift_cycles(t, forces.at("cl"), forces.at("cd"), transient, t_end);
      const Spectrum drag = amplitude_spectrum(t, forces.at("cd"), transient, t_end, pad, 1.5 / duration);
      // Uncertainty: the spread of the peak between the two halves of the window.
      const double middle = 0.5 * (transient + t_end);
      const Spectrum first = amplitude_spectrum(t, forces.at("cl"), transient, middle, pad, 3 / duration);
      const Spectrum second = amplitude_spectrum(t, forces.at("cl"), middle, t_end, pad, 3 / duration);
      const double scale = D / U0;
      out << "\nst = " << (verdict == std::string("yes") ? lift.peak_frequency * scale : NAN)
          << "\nlift_peak_st = " << lift.peak_frequency * scale
          << "\nst_half_window_spread = " << 0.5 * std::fabs(first.peak_frequency - second.peak_frequency) * scale
          << "\nst_bin_width = " << lift.resolution * scale
          << "\ncl_peak_amplitude = " << lift.peak_amplitude
          << "\ndrag_frequency_st = " << drag.peak_frequency * scale
          << "\ndrag_over_lift_frequency = " << drag.peak_frequency / std::max(lift.peak_frequency, 1e-300)
          << "\nspectrum_samples = " << lift.samples << "\nspectrum_duration = " << lift.duration;
      std::ostringstream csv;
      csv << std::setprecision(10) << "frequency,st,cl_amplitude,cd_amplitude\n";
      for (std::size_t k = 0; k < lift.frequency.size(); ++k)
        csv << lift.frequency[k] << ',' << lift.frequency[k] * scale << ',' << lift.amplitude[k]
            << ',' << (k < drag.amplitude.size() ? drag.amplitude[k] : 0.0) << '\n';
      isph::write_text_atomically(out_dir + "/spectrum.csv", csv.str());
    } catch (const std::runtime_error& e) {
      out << "\nlift_oscillates = no\nst = nan\nspectrum = " << e.what();
    }
    out << "\nlift_cycles = " << cycles.size();
    if (!cycles.empty()) {
      double duration = 0, amplitude = 0, st_min = INFINITY, st_max = 0, a_min = INFINITY, a_max = 0;
      for (const LiftCycle& c : cycles) {
        duration += c.period();
        amplitude += c.cl_amplitude() / cycles.size();
        st_min = std::min(st_min, D / (U0 * c.period()));
        st_max = std::max(st_max, D / (U0 * c.period()));
        a_min = std::min(a_min, c.cl_amplitude());
        a_max = std::max(a_max, c.cl_amplitude());
      }
      out << "\nst_cycles = " << cycles.size() * D / (U0 * duration) << "\nst_cycle_min = " << st_min
          << "\nst_cycle_max = " << st_max << "\ncl_amplitude_cycles = " << amplitude
          << "\ncl_amplitude_cycle_min = " << a_min << "\ncl_amplitude_cycle_max = " << a_max;
    }
    out << "\n";
    std::ostringstream cycle_csv;
    cycle_csv << std::setprecision(8) << "t_start,t_end,period,st,cl_min,cl_max,cl_amplitude,cd_mean\n";
    for (const LiftCycle& c : cycles)
      cycle_csv << c.t_start << ',' << c.t_end << ',' << c.period() << ',' << D / (U0 * c.period()) << ','
                << c.cl_min << ',' << c.cl_max << ',' << c.cl_amplitude() << ',' << c.cd_mean << '\n';
    isph::write_text_atomically(out_dir + "/force_cycles.csv", cycle_csv.str());
    if (window_length > 0)
      isph::write_text_atomically(out_dir + "/force_windows.csv",
                                  window_table(t, forces, transient, t_end, window_length, pad, D / U0));
    isph::write_text_atomically(out_dir + "/force_stats.txt", out.str());
    std::cout << out.str();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "isph-forces: error: " << e.what() << "\n";
    return 1;
  }
}
