// Kernel gradient correction (Bonet & Lok 1999; Randles & Libersky 1996), a swappable piece
// chosen by `scheme.gradient_correction`:
//   'none'          the paper: grad_a W_ab as it is (L = I);
//   'renormalised'  L_a grad_a W_ab with L_a = [ sum_b V_b (r_b - r_a) (x) grad_a W_ab ]^-1, so
//                   that sum_b V_b (f_b - f_a) L_a grad_a W_ab is exact for every linear field f,
//                   whatever the disorder, a truncated support or a change of resolution (V_b and
//                   h_ab vary) inside it;
//   'zero_sum'      Bonet & Lok's mixed correction: the gradient of the Shepard-corrected kernel,
//                   renormalised, L_a (grad_a W_ab - gamma_a W_ab) with gamma_a = G_a / S_a,
//                   G_a = sum_b V_b grad_a W_ab and S_a = sum_b V_b W_ab (b != a), and L_a the
//                   inverse of the (non-symmetric) moment of that gradient. Linear fields stay
//                   exact, and the corrected gradients of a row sum to zero.
// Why the zero sum matters: in the difference forms, particle a's own value enters its gradient
// and divergence as -f_a L_a G_a. On a balanced support G_a ~ 0; for a fine particle among
// coarse ones off any lattice (a stray of a refinement zone) |G_a| is of order 1/h. Its PPE row
// alone then sets its pressure (its volume is negligible to its neighbours), and one projection
// multiplies its velocity relative to theirs along L G by 1 + |L G|^2 / (rho sum_b |A_ab|), at
// every step whatever dt is (doc/refinement.md, "A stray can end a run"). With the zero sum that
// self-coupling is gone: the particle is carried by its neighbours' pressure field.
#pragma once
#include <memory>
#include <vector>

#include "input/options.hpp"
#include "particles/cell_list.hpp"

namespace isph {

/// The correction of every row of a neighbour list: the 2x2 matrix L_a (row-major; xy = yx
/// for 'renormalised') and, for 'zero_sum', gamma_a.
struct Renormalisation {
  std::vector<double> xx, xy, yx, yy;
  std::vector<double> gamma_x, gamma_y;  // 'zero_sum' only; empty otherwise
  bool zero_sum() const { return !gamma_x.empty(); }
  /// L_a applied to the vector (gx, gy), in place.
  void apply(std::size_t a, double& gx, double& gy) const {
    const double x = xx[a] * gx + xy[a] * gy, y = yx[a] * gx + yy[a] * gy;
    gx = x;
    gy = y;
  }
};

/// The sums over one row that L_a and gamma_a are made of, pair by pair: V_b F_ab and V_b W_ab
/// with r_ab = (dx, dy) = r_a - r_b (grad_a W_ab = F_ab r_ab).
struct MomentSums {
  double fxx = 0, fxy = 0, fyy = 0;  // sum V F r (x) r
  double gx = 0, gy = 0;             // G = sum V F r
  double s = 0, cx = 0, cy = 0;      // S = sum V W, c = sum V W r
  void add_gradient(double volume_F, double dx, double dy) {
    fxx += volume_F * dx * dx;
    fxy += volume_F * dx * dy;
    fyy += volume_F * dy * dy;
  }
  void add_value(double volume_F, double volume_W, double dx, double dy) {
    gx += volume_F * dx;
    gy += volume_F * dy;
    s += volume_W;
    cx += volume_W * dx;
    cy += volume_W * dy;
  }
  /// 'renormalised': L = M^-1, M = sum V (r_b - r_a) (x) grad W = -sum V F r (x) r.
  void renormalised(double& lxx, double& lxy, double& lyx, double& lyy) const;
  /// 'zero_sum': gamma = G / S and L = N^-1, N_ij = sum V (grad W - gamma W)_i (r_b - r_a)_j
  /// = M_ij + gamma_i c_j.
  void zero_sum(double& lxx, double& lxy, double& lyx, double& lyy, double& gamma_x, double& gamma_y) const;
};

/// L = N^-1 for the moment matrix N of one particle (row-major). On a full, regular support
/// N = I; a determinant below 1e-2 of that means the neighbours nearly lie on a line, where the
/// inverse would amplify noise instead of removing it: such a row keeps L = I (and returns false).
inline bool invert_moment_matrix(double nxx, double nxy, double nyx, double nyy, double& lxx,
                                 double& lxy, double& lyx, double& lyy) {
  const double det = nxx * nyy - nxy * nyx;
  if (!(det > 1e-2)) {
    lxx = lyy = 1.0;
    lxy = lyx = 0.0;
    return false;
  }
  lxx = nyy / det;
  lxy = -nxy / det;
  lyx = -nyx / det;
  lyy = nxx / det;
  return true;
}

/// Fills the 'renormalised' L for every row of `list` (F filled). Rows whose moment matrix is
/// close to singular (a particle with too few neighbours to span the plane) keep L = I.
void compute_renormalisation(const NeighbourList& list, const std::vector<double>& volume,
                             Renormalisation& L);

/// Fills the 'zero_sum' L and gamma for every row of `list` (F and W filled). A row whose N is
/// close to singular, or whose S vanishes, keeps L = I and gamma = 0.
void compute_zero_sum_correction(const NeighbourList& list, const std::vector<double>& volume,
                                 Renormalisation& L);

class GradientCorrection {
public:
  virtual ~GradientCorrection() = default;
  /// Whether update() needs the list's kernel values W (fill_kernel_gradients' `values`).
  virtual bool needs_kernel_values() const { return false; }
  /// Recomputes the matrices for the present neighbour list (F, and W if asked for, filled).
  virtual void update(const NeighbourList& list, const std::vector<double>& volume) = 0;
  /// The matrices, or nullptr where the operators run uncorrected.
  virtual const Renormalisation* matrices() const = 0;
};

std::unique_ptr<GradientCorrection> make_gradient_correction(Correction choice);

}  // namespace isph
