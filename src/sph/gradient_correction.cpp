#include "sph/gradient_correction.hpp"

#include <cmath>
#include <stdexcept>

namespace isph {

void MomentSums::renormalised(double& lxx, double& lxy, double& lyx, double& lyy) const {
  invert_moment_matrix(-fxx, -fxy, -fxy, -fyy, lxx, lxy, lyx, lyy);
}

void MomentSums::zero_sum(double& lxx, double& lxy, double& lyx, double& lyy, double& gamma_x,
                          double& gamma_y) const {
  // S is about 1 - V_a W_aa on a full support; a particle with almost no neighbours has none
  // to correct against.
  const bool shepard = s > 1e-3;
  gamma_x = shepard ? gx / s : 0.0;
  gamma_y = shepard ? gy / s : 0.0;
  if (!invert_moment_matrix(-fxx + gamma_x * cx, -fxy + gamma_x * cy, -fxy + gamma_y * cx,
                            -fyy + gamma_y * cy, lxx, lxy, lyx, lyy))
    gamma_x = gamma_y = 0.0;
}

namespace {

void resize_rows(Renormalisation& L, std::size_t n, bool zero_sum) {
  L.xx.resize(n);
  L.xy.resize(n);
  L.yx.resize(n);
  L.yy.resize(n);
  L.gamma_x.resize(zero_sum ? n : 0);
  L.gamma_y.resize(zero_sum ? n : 0);
}

}  // namespace

void compute_renormalisation(const NeighbourList& list, const std::vector<double>& volume,
                             Renormalisation& L) {
  const std::size_t n = list.rows();
  resize_rows(L, n, false);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    MomentSums m;
    for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k)
      m.add_gradient(volume[list.index[k]] * list.F[k], list.dx[k], list.dy[k]);
    m.renormalised(L.xx[a], L.xy[a], L.yx[a], L.yy[a]);
  }
}

void compute_zero_sum_correction(const NeighbourList& list, const std::vector<double>& volume,
                                 Renormalisation& L) {
  if (list.W.size() != list.F.size())
    throw std::logic_error("compute_zero_sum_correction: the neighbour list holds no kernel values");
  const std::size_t n = list.rows();
  resize_rows(L, n, true);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    MomentSums m;
    for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
      const double V = volume[list.index[k]];
      m.add_gradient(V * list.F[k], list.dx[k], list.dy[k]);
      m.add_value(V * list.F[k], V * list.W[k], list.dx[k], list.dy[k]);
    }
    m.zero_sum(L.xx[a], L.xy[a], L.yx[a], L.yy[a], L.gamma_x[a], L.gamma_y[a]);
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

class ZeroSum final : public GradientCorrection {
public:
  bool needs_kernel_values() const override { return true; }
  void update(const NeighbourList& list, const std::vector<double>& volume) override {
    compute_zero_sum_correction(list, volume, matrices_);
  }
  const Renormalisation* matrices() const override { return &matrices_; }

private:
  Renormalisation matrices_;
};

}  // namespace

std::unique_ptr<GradientCorrection> make_gradient_correction(Correction choice) {
  switch (choice) {
    case Correction::renormalised: return std::make_unique<Renormalised>();
    case Correction::zero_sum: return std::make_unique<ZeroSum>();
    case Correction::none: break;
  }
  return std::make_unique<NoCorrection>();
}

}  // namespace isph
