// isph-recirculation RUN_DIR [--fit-length L]
// Recirculation length from the time-averaged fields of a run (RUN_DIR/fields_mean.h5): the
// centreline u(x, 0) behind the rear face (x = D/2, body centred at x = 0), a least-squares
// cubic B-spline fit (GSL) and its root (recirculation.hpp). Writes RUN_DIR/recirculation.txt
// (key = value) and RUN_DIR/centreline.csv (x, sampled u, fitted u, its standard error).
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include "input/parameters.hpp"
#include "io/atomic_file.hpp"
#include "io/hdf5_io.hpp"
#include "recirculation.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]).rfind("-", 0) == 0) {
    std::cerr << "usage: isph-recirculation RUN_DIR [--fit-length L]\n";
    return 2;
  }
  const std::string dir = argv[1];
  double fit_length = 6;  // in D
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--fit-length" && i + 1 < argc) fit_length = std::atof(argv[++i]);
    else {
      std::cerr << "isph-recirculation: unknown argument '" << a << "'\n";
      return 2;
    }
  }
  try {
    const isph::Parameters p = isph::load_run_parameters(dir);
    isph::SamplingGrid grid;
    isph::AveragedFields fields;
    isph::read_averaged_fields(dir + "/fields_mean.h5", grid, fields);
    std::size_t row = grid.y.size();
    for (std::size_t j = 0; j < grid.y.size(); ++j)
      if (std::fabs(grid.y[j]) < 1e-9) row = j;
    if (row == grid.y.size()) throw std::runtime_error("the sampling grid has no node row on y = 0");
    const std::vector<double> u(fields.u.begin() + row * grid.x.size(),
                                fields.u.begin() + (row + 1) * grid.x.size());
    const double D = p.geometry.diameter, x_rear = 0.5 * D;
    const auto fit = isph::post::fit_recirculation(grid.x, u, x_rear, D, fit_length * D);
    std::ostringstream out;
    out << std::setprecision(6) << "samples = " << fields.samples << "\nt_first = " << fields.t_first
        << "\nt_last = " << fields.t_last << "\nx_rear = " << x_rear
        << "\nreversed_flow = " << (fit.reversed_flow ? "yes" : "no")
        << "\nroot_found = " << (fit.found ? "yes" : "no");
    if (fit.found)
      out << "\nroot_x = " << fit.root_x << "\nlr = " << fit.length_over_d
          << "\nlr_sigma = " << fit.length_sigma_over_d;
    else
      out << "\nlr = " << (fit.reversed_flow ? "nan" : "0");
    out << "\nfit_breakpoints = " << fit.breakpoints << "\nfit_residual_rms = " << fit.residual_rms << "\n";
    std::ostringstream csv;
    csv << std::setprecision(10) << "x,u,u_fit,u_fit_sigma\n";
    for (std::size_t i = 0; i < fit.x.size(); ++i)
      csv << fit.x[i] << ',' << fit.u[i] << ',' << fit.u_fit[i] << ',' << fit.u_fit_sigma[i] << '\n';
    isph::write_text_atomically(dir + "/centreline.csv", csv.str());
    isph::write_text_atomically(dir + "/recirculation.txt", out.str());
    std::cout << out.str();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "isph-recirculation: error: " << e.what() << "\n";
    return 1;
  }
}
