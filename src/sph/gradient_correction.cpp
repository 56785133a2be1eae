#include "sph/gradient_correction.hpp"

#include <cmath>
#include <stdexcept>

namespace isph {

void compute_renormalisation(const NeighbourList& list, const std::vector<double>& volume,
                             Renormalisation& L) {
  const std::size_t n = list.rows();
  L.xx.resize(n);
  L.xy.resize(n);
  L.yy.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    // M = sum_b V_b (r_b - r_a) (x) grad_a W_ab = -sum_b V_b F r_ab (x) r_ab (list: dx = x_a - x_b).
    double mxx = 0, mxy = 0, myy = 0;
    for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
      const double F = volume[list.index[k]] * list.F[k], dx = list.dx[k], dy = list.dy[k];
      mxx += F * dx * dx;
      mxy += F * dx * dy;
      myy += F * dy * dy;
    }
    invert_moment_matrix(-mxx, -mxy, -myy, L.xx[a], L.xy[a], L.yy[a]);
  }
}

namespace {

class NoCorrection final : public GradientCorrection {
public:
  void update(const NeighbourList&, const std::vector<double>&) override {}
  const Renormalisation* matrices() const override { return nullptr; }
};

class Renormalised final : public GradientCorrection {
public:
  void update(const NeighbourList& list, const std::vector<double>& volume) override {
    compute_renormalisation(list, volume, matrices_);
  }
  const Renormalisation* matrices() const override { return &matrices_; }

private:
  Renormalisation matrices_;
};

}  // namespace

std::unique_ptr<GradientCorrection> make_gradient_correction(Correction choice) {
  switch (choice) {
    case Correction::renormalised: return std::make_unique<Renormalised>();
    case Correction::none: break;
  }
  return std::make_unique<NoCorrection>();
}

}  // namespace isph
