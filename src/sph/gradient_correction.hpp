// Kernel gradient correction (Bonet & Lok 1999; Randles & Libersky 1996): the renormalisation
// matrix L_a = [ sum_b V_b (r_b - r_a) (x) grad_a W_ab ]^-1, so that the corrected gradient
// sum_b V_b (f_b - f_a) L_a grad_a W_ab is exact for every linear field f, whatever the particle
// disorder, a truncated support or a change of resolution (V_b and h_ab vary) inside it. A swappable piece chosen by `scheme.gradient_correction`:
// 'none' (the paper, L = I) or 'renormalised'.
#pragma once
#include <memory>
#include <vector>

#include "input/options.hpp"
#include "particles/cell_list.hpp"

namespace isph {

/// The symmetric 2x2 matrix L_a of every row of a neighbour list.
struct Renormalisation {
  std::vector<double> xx, xy, yy;
  /// L_a applied to the vector (gx, gy), in place.
  void apply(std::size_t a, double& gx, double& gy) const {
    const double x = xx[a] * gx + xy[a] * gy, y = xy[a] * gx + yy[a] * gy;
    gx = x;
    gy = y;
  }
};

class GradientCorrection {
public:
  virtual ~GradientCorrection() = default;
  /// Recomputes the matrices for the present neighbour list (F filled).
  virtual void update(const NeighbourList& list, const std::vector<double>& volume) = 0;
  /// The matrices, or nullptr where the operators run uncorrected.
  virtual const Renormalisation* matrices() const = 0;
};

/// L = M^-1 for the moment matrix M = sum_b V (r_b - r_a) (x) grad_a W_ab of one particle
/// (symmetric: xx, xy, yy). On a full, regular support M = I; a determinant below 1e-2 of that
/// means the neighbours nearly lie on a line, where the inverse would amplify noise instead of
/// removing it: such a row keeps L = I.
inline void invert_moment_matrix(double mxx, double mxy, double myy, double& lxx, double& lxy,
                                 double& lyy) {
  const double det = mxx * myy - mxy * mxy;
  if (!(det > 1e-2)) {
    lxx = lyy = 1.0;
    lxy = 0.0;
    return;
  }
  lxx = myy / det;
  lxy = -mxy / det;
  lyy = mxx / det;
}

/// Fills L for every row of `list`. Rows whose moment matrix is close to singular (a particle
/// with too few neighbours to span the plane) keep L = I.
void compute_renormalisation(const NeighbourList& list, const std::vector<double>& volume,
                             Renormalisation& L);

std::unique_ptr<GradientCorrection> make_gradient_correction(Correction choice);

}  // namespace isph
