// Wall boundary conditions (paper section 2.3, and Adami, Hu & Adams 2012 for the extrapolated
// forms). Edge and dummy particles are fixed. Two swappable rules, chosen by the namelist:
//  - WallPressureRule (`scheme.wall_pressure`): either a dummy's pressure follows its edge
//    particle's by p_dummy = p_edge + offset_dummy (the PPE carries the offsets to its
//    right-hand side; edge particles are PPE unknowns with the fluid), or every wall particle's
//    pressure is extrapolated from the fluid around it with the wall-normal momentum balance
//    (the PPE then has one extrapolation row per wall particle).
//  - WallVelocityRule (`scheme.wall_velocity`): the velocity the viscous term sees at wall
//    particles, zero (the paper) or the no-slip mirror of the fluid velocity around them.
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "input/options.hpp"
#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

namespace isph {

/// For every owned wall particle w (rows of the neighbour list), its fluid neighbours f with
/// the weight V_f W_wf (kernel at h_wf) and r_wf = r_w - r_f: the Shepard interpolation stencil of Adami et
/// al. (2012) Eqs. 22 and 27; with the depth d_w of w behind its wall's surface and the
/// W-weighted mean distance of those fluid particles in front of it.
struct WallStencil {
  std::vector<std::int32_t> wall;    // particle index of each stencil row
  std::vector<std::int64_t> offset;  // row i: entries offset[i] .. offset[i+1]-1
  std::vector<std::int32_t> fluid;
  std::vector<double> weight, dx, dy;
  std::vector<double> weight_sum;    // sum_f W_wf of each row
  std::vector<double> depth;         // d_w >= 0 (edge particles on the surface: 0) [length]
  std::vector<double> fluid_distance;  // sum_f W_wf d_f / sum_f W_wf [length]
  std::vector<std::int32_t> row_of;  // particle index -> stencil row (-1: fluid or a ghost)
  std::size_t rows() const { return wall.size(); }
};

/// Builds the stencil from the neighbour list; `W(r, h)` is the kernel, `distance(wall, x, y)` the
/// signed distance of a point from the surface of `wall`, positive on the fluid side.
template <class KernelValue, class Distance>
void build_wall_stencil(const NeighbourList& list, const ParticleStore& s, KernelValue&& W,
                        Distance&& distance, WallStencil& st) {
  st.wall.clear();
  st.offset.assign(1, 0);
  st.fluid.clear();
  st.weight.clear();
  st.dx.clear();
  st.dy.clear();
  st.weight_sum.clear();
  st.depth.clear();
  st.fluid_distance.clear();
  st.row_of.assign(s.size(), -1);
  for (std::size_t a = 0; a < list.rows(); ++a) {
    if (s.kind[a] == Kind::fluid) continue;
    double sum = 0, distance_sum = 0;
    for (std::int64_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
      const std::int32_t b = list.index[k];
      if (s.kind[b] != Kind::fluid) continue;
      const double w = s.volume[b] * W(std::sqrt(list.r2[k]), pair_smoothing_length(s.h[a], s.h[b]));
      distance_sum += w * std::max(distance(s.wall[a], s.x[b], s.y[b]), 0.0);
      st.fluid.push_back(b);
      st.weight.push_back(w);
      st.dx.push_back(list.dx[k]);
      st.dy.push_back(list.dy[k]);
      sum += w;
    }
    st.row_of[a] = static_cast<std::int32_t>(st.wall.size());
    st.wall.push_back(static_cast<std::int32_t>(a));
    st.offset.push_back(static_cast<std::int64_t>(st.fluid.size()));
    st.weight_sum.push_back(sum);
    // An edge particle on the surface counts as on it (its distance is round-off); with
    // geometry.wall_layout = 'half_spacing' it lies half a spacing behind.
    const double depth = std::max(-distance(s.wall[a], s.x[a], s.y[a]), 0.0);
    st.depth.push_back(depth > 1e-9 * s.h[a] ? depth : 0.0);
    st.fluid_distance.push_back(sum > 0 ? distance_sum / sum : 0.0);
  }
}

/// Value of `field` at the wall point dummy d takes its pressure from: its owner edge
/// particle's, or with an interpolation partner (scheme.dummy_pressure_point = 'foot_point',
/// geometry/channel.cpp) the linear interpolation at the foot of its normal.
inline double at_dummy_source(const ParticleStore& s, const std::vector<double>& field, std::size_t d) {
  const std::int32_t o = s.owner[d], q = s.partner[d];
  if (q < 0) return field[o];
  return s.owner_weight[d] * field[o] + (1 - s.owner_weight[d]) * field[q];
}

class WallPressureRule {
public:
  virtual ~WallPressureRule() = default;
  /// Whether every wall particle is a PPE unknown with an extrapolation row (else dummies
  /// follow their edge particles and are not unknowns).
  virtual bool extrapolates() const { return false; }
  /// Whether the wall pressure carries the body force's wall-normal balance (dp/dn = rho f . n).
  /// The PPE source must then not see the body force's share of u* (dt f) flowing into the
  /// walls as well, or the pressure takes that balance twice (a fluid at rest under gravity
  /// then rises at dt g every step: Hydrostatic.*).
  virtual bool carries_body_force() const { return false; }
  /// offset[d] for every dummy d (0 elsewhere) given the body force on the fluid: the drive
  /// F_e along x and gravity along y.
  virtual void offsets(const ParticleStore& particles, double body_force_x, double body_force_y, double density,
                       std::vector<double>& offset) const = 0;
  /// Sets every dummy's pressure from the solved unknowns (a ghost dummy's is refreshed from
  /// its rank afterwards).
  virtual void apply(ParticleStore& particles, const std::vector<double>& offset) const;
};

/// 'copy_normal': offset 0, the paper's "allocated to the dummy particles in their normal
///   direction" (dp/dn = 0 at the wall).
/// 'body_force': offset rho f . (r_dummy - r_edge) (r_edge: at_dummy_source of x and y; f = (F_e,
///   physics.gravity_y), the wall-normal momentum balance dp/dn = rho f . n of a wall at rest
///   (viscous part neglected), so the driving force does not push fluid into the front of the
///   body and a fluid at rest under gravity keeps its hydrostatic pressure into the wall.
/// 'extrapolated': Adami et al. (2012) Eq. 27 with the wall at rest,
///   p_w = [sum_f p_f W_wf + rho f . sum_f r_wf W_wf] / sum_f W_wf,
///   for edge and dummy particles alike, solved with the PPE (pressure/ppe_solver.hpp).
std::unique_ptr<WallPressureRule> make_wall_pressure_rule(WallPressure rule);

class WallVelocityRule {
public:
  virtual ~WallVelocityRule() = default;
  /// Velocities the viscous term uses: the fluid's own, and at wall particles the rule's value.
  /// Writes the owned wall rows of (u_out, v_out); the caller refreshes the ghosts.
  virtual void wall_velocities(const WallStencil& stencil, const std::vector<double>& u,
                               const std::vector<double>& v, std::vector<double>& u_out,
                               std::vector<double>& v_out) const = 0;
  /// False where wall particles simply keep their zero velocity (nothing to compute).
  virtual bool computes() const = 0;
};

/// 'zero': the wall particles' own velocity, zero (the paper).
/// 'extrapolated': the fluid velocity mirrored through the wall, so that the no-slip condition
///   holds at the wall surface and the viscous stress there is not under-estimated:
///   u_w = -(d_w / d_f) sum_f u_f W_wf / sum_f W_wf, d_f the W-weighted mean distance of those
///   fluid particles from the surface. This is Adami et al. (2012) Eqs. 22-23 with the mirror
///   scaled as in Morris et al. (1997) (u_B = -(d_B / d_A) u_A), so that a linear profile is
///   continued exactly: our edge particles sit on the surface (d_w = 0, u_w = 0), where Adami's
///   plain mirror, made for walls half a spacing in front of the first wall layer, would put a
///   spurious slip velocity of the opposite sign and over-estimate the wall shear.
std::unique_ptr<WallVelocityRule> make_wall_velocity_rule(WallVelocity rule);

}  // namespace isph
