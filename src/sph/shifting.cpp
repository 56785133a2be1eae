#include "sph/shifting.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "sph/kernels.hpp"
#include "sph/operators.hpp"

namespace isph {

namespace {

class NoShifting final : public ParticleShifting {
public:
  bool moves_particles() const override { return false; }
  void shift(const NeighbourList&, const DomainBox&, double, double, ParticleStore&,
             const Renormalisation*) override {}
};

// What every shifting law shares: a displacement dr_a per fluid particle (the law), then the
// velocity carried to the shifted position, u_a += (dr_a . grad) u_a with
// grad u = sum_b V_b u_ba grad_a W_ab (Xu et al. 2009 Eq. 24), or with the run's corrected
// kernel gradient (scheme.shifting_gradient = 'corrected'), then the move.
class DisplacementShifting : public ParticleShifting {
public:
  void shift(const NeighbourList& list, const DomainBox& box, double max_speed, double dt,
             ParticleStore& s, const Renormalisation* taylor_gradient) final {
    const std::size_t n = list.rows();
    shift_x_.assign(n, 0.0);
    shift_y_.assign(n, 0.0);
    velocity_x_.resize(n);
    velocity_y_.resize(n);
    displacement(list, box, max_speed, dt, s);
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      // A shift is a small fraction of a spacing. Two particles that have closed to a sliver
      // of one (on the exact stagnation line of an unperturbed lattice, where symmetry leaves
      // them no way aside) would get a shift of the law's 1 / r^2 size and be thrown through
      // a wall: it is capped at a fifth of the particle's spacing, which still parts them over
      // a few steps and which the shipped cases' shifts stay below.
      const double limit = max_shift_over_spacing * std::sqrt(s.volume[a]);
      const double length = std::hypot(shift_x_[a], shift_y_[a]);
      if (length > limit) {
        shift_x_[a] *= limit / length;
        shift_y_[a] *= limit / length;
      }
      const VelocityGradient g = velocity_gradient(list, s.u, s.v, s.volume, a, taylor_gradient);
      velocity_x_[a] = s.u[a] + shift_x_[a] * g.dudx + shift_y_[a] * g.dudy;
      velocity_y_[a] = s.v[a] + shift_x_[a] * g.dvdx + shift_y_[a] * g.dvdy;
    }
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      s.x[a] = box.wrap_x(s.x[a] + shift_x_[a]);
      s.y[a] += shift_y_[a];
      s.u[a] = velocity_x_[a];
      s.v[a] = velocity_y_[a];
    }
  }

  static constexpr double max_shift_over_spacing = 0.2;

protected:
  /// Fills shift_x_, shift_y_ for the fluid rows of `list` (positions as moved this step).
  virtual void displacement(const NeighbourList& list, const DomainBox& box, double max_speed,
                            double dt, const ParticleStore& s) = 0;
  std::vector<double> shift_x_, shift_y_;

private:
  std::vector<double> velocity_x_, velocity_y_;
};

// Xu, Stansby & Laurence (2009) Eq. 23: dr_a = C alpha sum_b (rbar_a^2 / r_ab^2) n_ab,
// alpha = max|u| dt, rbar_a the mean neighbour distance. Distances from the moved positions.
class XuShifting final : public DisplacementShifting {
public:
  explicit XuShifting(double c) : c_(c) {}

private:
  void displacement(const NeighbourList& list, const DomainBox& box, double max_speed, double dt,
                    const ParticleStore& s) override {
    const std::size_t n = list.rows();
    const double alpha = max_speed * dt;
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      const std::int64_t begin = list.offset[a], end = list.offset[a + 1];
      if (begin == end) continue;
      double mean_distance = 0;
      for (std::int64_t k = begin; k < end; ++k) {
        const std::int32_t b = list.index[k];
        const double dx = box.wrap_dx(s.x[a] - s.x[b]), dy = box.wrap_dy(s.y[a] - s.y[b]);
        mean_distance += std::sqrt(dx * dx + dy * dy);  // not std::hypot: 10x slower, no gain here
      }
      mean_distance /= static_cast<double>(end - begin);
      double sx = 0, sy = 0;
      for (std::int64_t k = begin; k < end; ++k) {
        const std::int32_t b = list.index[k];
        const double dx = box.wrap_dx(s.x[a] - s.x[b]), dy = box.wrap_dy(s.y[a] - s.y[b]);
        const double r2 = dx * dx + dy * dy;
        if (r2 <= 0) continue;
        const double w = mean_distance * mean_distance / (r2 * std::sqrt(r2));
        sx += w * dx;
        sy += w * dy;
      }
      shift_x_[a] = c_ * alpha * sx;
      shift_y_[a] = c_ * alpha * sy;
    }
  }

  double c_;
};

// Fickian shifting of Lind, Xu, Stansby & Rogers (2012): particles diffuse down the gradient
// of the particle concentration C_a = sum_b V_b W_ab, dr_a = -D grad C_a with
// grad C_a = sum_b V_b (1 + R (W_ab / W(dr_ab))^n) grad_a W_ab (R = 0.2, n = 4: their
// anti-clumping term; dr_ab = h_ab / h_over_dr, the pair's spacing), and the velocity-scaled
// coefficient D = A h_a |u_a| dt (Skillen et al. 2013), so the shift is a fraction of the
// distance a particle travels in the step. Wall particles are neighbours with full weight: the
// dummy layers complete the support at a wall, so C has no wall deficit and fluid is not drawn
// into (or pushed off) the wall. Pairs and kernel weights from this step's list, i.e. from the
// positions before the move.
template <class K>
class FickianShifting final : public DisplacementShifting {
public:
  FickianShifting(double a, double h_over_dr) : a_(a), f_dr_(K::f(1.0 / h_over_dr)) {}

private:
  void displacement(const NeighbourList& list, const DomainBox&, double, double dt,
                    const ParticleStore& s) override {
    constexpr double R = 0.2;
    const std::size_t n = list.rows();
#pragma omp parallel for schedule(static)
    for (std::size_t a = 0; a < n; ++a) {
      if (s.kind[a] != Kind::fluid) continue;
      double gx = 0, gy = 0;
      for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
        const std::int32_t b = list.index[k];
        // W_ab / W(dr_ab) at the same h_ab: the ratio of the kernel's shape function.
        const double h_ab = pair_smoothing_length(s.h[a], s.h[b]);
        const double ratio = K::f(std::sqrt(list.r2[k]) / h_ab) / f_dr_;
        const double ratio2 = ratio * ratio;
        const double w = s.volume[b] * (1 + R * ratio2 * ratio2) * list.F[k];
        gx += w * list.dx[k];
        gy += w * list.dy[k];
      }
      const double D = a_ * s.h[a] * std::sqrt(s.u[a] * s.u[a] + s.v[a] * s.v[a]) * dt;
      shift_x_[a] = -D * gx;
      shift_y_[a] = -D * gy;
    }
  }

  double a_;
  double f_dr_;  // the shape function at one spacing, f(dr / h)
};

}  // namespace

std::unique_ptr<ParticleShifting> make_shifting(const ShiftingChoice& c) {
  switch (c.law) {
    case ShiftingLaw::xu2009: return std::make_unique<XuShifting>(c.xu_coefficient);
    case ShiftingLaw::lind2012:
      return Kernel(c.kernel).visit(1.0, [&](auto kernel) -> std::unique_ptr<ParticleShifting> {
        using K = typename decltype(kernel)::kernel_type;
        return std::make_unique<FickianShifting<K>>(c.fickian_coefficient, c.h_over_dr);
      });
    case ShiftingLaw::none: break;
  }
  return std::make_unique<NoShifting>();
}

}  // namespace isph
