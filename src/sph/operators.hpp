// SPH operators of the paper (section 2.2), for constant density so m_b / rho_b = V = dr^2:
//   Eq. 10  (grad p / rho)_a = sum_b V (p_a + p_b) / rho  grad_a W_ab
//   Eq. 11  (div u)_a        = -sum_b V u_ab . grad_a W_ab
//   Eq. 12  viscous term, Monaghan (1992) or Morris et al. (1997) form (ViscousTerm)
//   Eq. 13  (div grad p / rho)_a = sum_b A_ab (p_a - p_b),
//           A_ab = 2 V / rho (r_ab . grad_a W_ab) / (r^2 + eta^2)   (A_ab < 0)
// With a Renormalisation (sph/gradient_correction.hpp) grad_a W_ab becomes L_a grad_a W_ab in
// the gradient, the divergence and, optionally, the Laplacian weight.
// All loops are gathers: row a reads its neighbours and writes only entry a.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"
#include "sph/gradient_correction.hpp"

namespace isph {

/// Eq. 11 for every particle; with `L`, the corrected form sum_b V (u_b - u_a) . L_a grad_a W_ab.
void velocity_divergence(const NeighbourList& list, const std::vector<double>& u,
                         const std::vector<double>& v, double volume, std::vector<double>& div,
                         const Renormalisation* L = nullptr);

/// The two standard forms of the SPH pressure gradient.
enum class GradientForm {
  symmetric,   // Eq. 10: sum_b V (p_a + p_b) grad W; conserves momentum, depends on the level
  difference,  // sum_b V (p_b - p_a) grad W; independent of the level, not pairwise symmetric
};

/// The pressure gradient divided by rho for every particle; with `L`, L_a times the sum
/// (exact for linear p with the difference form).
void pressure_gradient(const NeighbourList& list, const std::vector<double>& p, double volume,
                       double density, std::vector<double>& gx, std::vector<double>& gy,
                       GradientForm form = GradientForm::symmetric,
                       const Renormalisation* L = nullptr);

/// The Laplacian weight A_ab of Eq. 13 for one pair.
inline double laplacian_weight(double F, double r2, double eta2, double volume, double density) {
  return 2.0 * volume / density * F * r2 / (r2 + eta2);
}

/// The same weight with the renormalised kernel gradient: r_ab . grad_a W_ab = F r^2 becomes
/// r_ab . L_a grad_a W_ab (Eq. 13 with the corrected gradient; the plain weight where L = I).
inline double corrected_laplacian_weight(const Renormalisation& L, std::size_t a, double dx,
                                         double dy, double F, double r2, double eta2,
                                         double volume, double density) {
  double gx = F * dx, gy = F * dy;
  L.apply(a, gx, gy);
  return 2.0 * volume / density * (dx * gx + dy * gy) / (r2 + eta2);
}

/// Eq. 13 applied to a scalar field (used by tests and diagnostics; the PPE assembles the
/// same weights into a matrix); with `L`, the corrected weight.
void scalar_laplacian(const NeighbourList& list, const std::vector<double>& f, double volume,
                      double density, double eta2, std::vector<double>& lap,
                      const Renormalisation* L = nullptr);

/// The viscous term nu lap(u) (Eq. 12), a swappable piece chosen by `scheme.viscous`.
class ViscousTerm {
public:
  virtual ~ViscousTerm() = default;
  /// Acceleration of each fluid particle (zero for wall particles, which do not move).
  virtual void accelerations(const NeighbourList& list, const std::vector<Kind>& kind,
                             const std::vector<double>& u, const std::vector<double>& v,
                             std::vector<double>& ax, std::vector<double>& ay) const = 0;
  /// Acceleration of a due to b alone; the force on b is -m times this.
  virtual void pair(double u_ab, double v_ab, double dx, double dy, double r2, double F,
                    double& ax, double& ay) const = 0;
};

/// `name`: 'monaghan' or 'morris'. nu [length^2/time], V = dr^2, eta2 = eta^2.
std::unique_ptr<ViscousTerm> make_viscous_term(const std::string& name, double nu, double volume,
                                               double eta2);

}  // namespace isph
