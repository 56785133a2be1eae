// Extrapolated wall conditions (boundary/walls.hpp, Adami et al. 2012 with the Morris et al.
// 1997 mirror scaling): the wall velocity continues a linear shear profile exactly into the
// wall, so the viscous term of a linear shear flow vanishes next to the plate as it does in the
// bulk; and the PPE's wall extrapolation rows hold exactly for the pressure field of the wall-
// normal momentum balance, p = rho F_e x, at the body.
#include <gtest/gtest.h>

#include <cmath>

#include "boundary/walls.hpp"
#include "geometry/channel.hpp"
#include "pressure/ppe_solver.hpp"
#include "sph/kernels.hpp"
#include "sph/operators.hpp"

using namespace isph;

namespace {

struct ChannelWithList {
  Parameters params;
  Channel channel;
  NeighbourList list;
  WallStencil stencil;
  explicit ChannelWithList(const std::vector<std::string>& keys)
      : params(default_parameters(keys)), channel(build_channel(params)) {
    auto& s = channel.particles;
    Kernel(params.scheme.kernel).visit(params.smoothing_length(), [&](auto k) {
      using K = typename decltype(k)::kernel_type;
      CellList cells(channel.box, k.radius());
      cells.bin(s.x, s.y);
      build_neighbour_list(cells, channel.box, s.x, s.y, s.h, K::support, list);
      fill_kernel_gradients(k, s.h, list);
      build_wall_stencil(list, s, [](double r, double h) { return ScaledKernel<K>{h}.W(r); },
                         [&](Wall w, double x, double y) { return channel.distance_to_wall(w, x, y); },
                         stencil);
    });
  }
};

// Max |viscous acceleration| of the fluid within two supports of the bottom plate for the
// linear shear u = gamma (y + H/2), v = 0 (exact Laplacian: 0).
double near_wall_viscous_error(WallVelocity wall_velocity, double* wall_mismatch) {
  ChannelWithList c({"geometry.body=none", "geometry.channel_height=1", "geometry.upstream_length=0",
                     "geometry.downstream_length=1", "geometry.dr=0.05", "physics.reynolds=10"});
  const auto& s = c.channel.particles;
  const double gamma = 2.0, half = 0.5;
  std::vector<double> u(s.size(), 0.0), v(s.size(), 0.0);
  for (std::size_t a = 0; a < s.size(); ++a)
    if (s.kind[a] == Kind::fluid) u[a] = gamma * (s.y[a] + half);
  std::vector<double> uw = u, vw = v;
  make_wall_velocity_rule(wall_velocity)->wall_velocities(c.stencil, u, v, uw, vw);
  *wall_mismatch = 0;
  for (std::size_t i = 0; i < c.stencil.rows(); ++i) {
    const std::int32_t w = c.stencil.wall[i];
    if (s.wall[w] != Wall::bottom_plate || c.stencil.weight_sum[i] <= 0) continue;
    *wall_mismatch = std::max(*wall_mismatch, std::fabs(uw[w] - gamma * (s.y[w] + half)));
  }
  const double dr = c.params.geometry.dr;
  const double h = c.params.smoothing_length();
  auto viscous = make_viscous_term(ViscousForm::morris, c.params.kinematic_viscosity(), 0.01);
  std::vector<double> ax, ay;
  viscous->accelerations(c.list, s, uw, vw, ax, ay);
  double worst = 0;
  for (std::size_t a = 0; a < s.size(); ++a)
    if (s.kind[a] == Kind::fluid && s.y[a] + half < 2 * 3 * h) worst = std::max(worst, std::fabs(ax[a]));
  return worst / (c.params.kinematic_viscosity() * gamma / dr);  // against the wall shear scale
}

}  // namespace

TEST(WallVelocity, MirroredVelocityContinuesALinearShearIntoThePlate) {
  double mismatch = 0, zero_mismatch = 0;
  const double mirrored = near_wall_viscous_error(WallVelocity::extrapolated, &mismatch);
  const double zero = near_wall_viscous_error(WallVelocity::zero, &zero_mismatch);
  std::printf("linear shear at the plate: viscous error %.3g (mirrored wall) vs %.3g (zero wall)\n",
              mirrored, zero);
  EXPECT_LT(mismatch, 1e-12);     // u_w = gamma (y_w + H/2) = -gamma d_w exactly
  EXPECT_LT(mirrored, 1e-3 * zero);
  EXPECT_GT(zero, 0.05);          // a zero-velocity wall (measured 0.108) under-resolves the wall shear
}

TEST(WallPressure, ExtrapolationRowsHoldForTheWallNormalMomentumBalance) {
  ChannelWithList c({"geometry.body=circle", "geometry.upstream_length=3",
                     "geometry.downstream_length=5", "geometry.dr=0.1"});
  const auto& s = c.channel.particles;
  PressureSystem sys;
  number_unknowns(s, s.size(), true, MPI_COMM_WORLD, sys, true);
  std::vector<double> divergence(s.size(), 0.0), offsets(s.size(), 0.0);
  PressureOptions options;
  options.wall_stencil = &c.stencil;
  options.body_force_x = 0.7;
  options.wall_row_scale = 3.0;
  const double rho = 1.0;
  assemble_pressure_system(c.list, s, divergence, offsets, 0.01, rho, 0.01, -1,
                           sys, options);
  // p = rho F_e x: the pressure whose gradient balances the driving force.
  auto exact = [&](std::int32_t column) { return rho * 0.7 * s.x[sys.row_particle[column]]; };
  int checked = 0;
  double worst = 0;
  for (std::size_t r = 0; r < sys.rows(); ++r) {
    const auto a = sys.row_particle[r];
    if (s.wall[a] != Wall::body || sys.source_row[r]) continue;
    if (c.stencil.weight_sum[c.stencil.row_of[a]] <= 0) continue;  // tied to its edge particle
    double residual = -sys.rhs[r];
    for (std::int64_t k = sys.row_offset[r]; k < sys.row_offset[r + 1]; ++k)
      residual += sys.value[k] * exact(sys.column[k]);
    worst = std::max(worst, std::fabs(residual) / options.wall_row_scale);
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 1e-12);
  // Every fluid row is a divergence row and every wall row an extrapolation row.
  for (std::size_t r = 0; r < sys.rows(); ++r)
    EXPECT_EQ(sys.source_row[r] != 0, s.kind[sys.row_particle[r]] == Kind::fluid);
}

namespace {
// Largest |p_dummy - p(foot)| over the body's dummies for a linear pressure on the edge
// particles, with the dummies set by the copy_normal rule (offset 0).
double dummy_foot_error(const std::string& point, double* edge_spacing) {
  const Parameters p = default_parameters({"geometry.body=circle", "geometry.dr=0.1",
                                           "scheme.dummy_pressure_point=" + point});
  Channel ch = build_channel(p);
  ParticleStore& s = ch.particles;
  auto linear = [](double x, double y) { return 2.0 * x - 3.0 * y; };
  for (std::size_t a = 0; a < s.size(); ++a) s.p[a] = s.kind[a] == Kind::edge ? linear(s.x[a], s.y[a]) : 0.0;
  auto rule = make_wall_pressure_rule(WallPressure::copy_normal);
  std::vector<double> offset;
  rule->offsets(s, 0.0, 0.0, 1.0, offset);
  rule->apply(s, offset);
  double worst = 0, owner_offset = 0;
  int dummies = 0, partnered = 0;
  *edge_spacing = 0;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.wall[a] != Wall::body || s.kind[a] != Kind::dummy) continue;
    const WallPoint foot = ch.body->closest_surface_point(s.x[a], s.y[a]);
    worst = std::max(worst, std::fabs(s.p[a] - linear(foot.x, foot.y)));
    owner_offset = std::max(owner_offset, std::hypot(s.x[s.owner[a]] - foot.x, s.y[s.owner[a]] - foot.y));
    ++dummies;
    partnered += s.partner[a] >= 0;
    if (s.partner[a] >= 0) {
      EXPECT_GE(s.owner_weight[a], 0.5);  // the owner is the nearer of the two
      EXPECT_LE(s.owner_weight[a], 1.0);
      *edge_spacing = std::max(*edge_spacing, std::hypot(s.x[s.owner[a]] - s.x[s.partner[a]],
                                                         s.y[s.owner[a]] - s.y[s.partner[a]]));
    }
  }
  std::printf("%s: %d of %d body dummies interpolate; owner up to %.4f D from the foot\n",
              point.c_str(), partnered, dummies, owner_offset);
  return worst;
}
}  // namespace

TEST(WallPressure, FootPointDummiesTakeTheWallPressureAtTheirFoot) {
  double spacing = 0, unused = 0;
  const double foot = dummy_foot_error("foot_point", &spacing);
  const double nearest = dummy_foot_error("nearest_edge", &unused);
  std::printf("linear wall pressure, |p_dummy - p(foot)|: %.3g (foot point) vs %.3g (nearest edge)\n",
              foot, nearest);
  // The partners are neighbours on the edge ring (spacing pi D / 32 at D/10).
  EXPECT_NEAR(spacing, M_PI / 32, 1e-3);
  // Nearest edge: off by up to half a spacing along the wall (|grad p| = sqrt(13)).
  EXPECT_GT(nearest, 0.3 * 0.5 * spacing * std::sqrt(13.0));
  // Foot point: only the chord's sagitta, R (1 - cos(pi / 32)) = 0.0024 D, remains.
  EXPECT_LT(foot, std::sqrt(13.0) * 0.5 * (1 - std::cos(M_PI / 32)) * 1.01);
  EXPECT_LT(foot, 0.1 * nearest);
}

TEST(WallPressure, PressureRowsEliminateInterpolatedDummiesExactly) {
  // The PPE rows with the dummies eliminated (p_dummy = at_dummy_source + offset) give the same
  // residual as the Laplacian summed over every neighbour with the dummies' pressures set.
  ChannelWithList c({"geometry.body=circle", "geometry.upstream_length=3",
                     "geometry.downstream_length=5", "geometry.dr=0.1",
                     "scheme.dummy_pressure_point=foot_point"});
  auto& s = c.channel.particles;
  PressureSystem sys;
  number_unknowns(s, s.size(), true, MPI_COMM_WORLD, sys, false);
  std::vector<double> divergence(s.size(), 0.0), offset;
  for (std::size_t a = 0; a < s.size(); ++a) {
    s.p[a] = std::sin(s.x[a]) * std::cos(2 * s.y[a]) + 0.3 * s.x[a];  // any smooth field
    divergence[a] = std::cos(s.x[a] + s.y[a]);
  }
  auto rule = make_wall_pressure_rule(WallPressure::body_force);
  rule->offsets(s, 0.7, 0.0, 1.0, offset);
  rule->apply(s, offset);
  const double rho = 1.0, dr = 0.1, dt = 0.01, h = c.params.smoothing_length(), eta2 = 0.01 * h * h;
  assemble_pressure_system(c.list, s, divergence, offset, dt, rho, 0.01, -1, sys);
  int checked = 0, with_partner = 0;
  double worst = 0;
  for (std::size_t r = 0; r < sys.rows(); ++r) {
    const auto a = sys.row_particle[r];
    if (std::hypot(s.x[a], s.y[a]) > 1.0) continue;  // rows around the body
    double assembled = -sys.rhs[r];
    for (std::int64_t k = sys.row_offset[r]; k < sys.row_offset[r + 1]; ++k)
      assembled += sys.value[k] * s.p[sys.row_particle[sys.column[k]]];
    double direct = divergence[a] / dt;
    for (std::int64_t k = c.list.offset[a]; k < c.list.offset[a + 1]; ++k) {
      const auto b = c.list.index[k];
      with_partner += s.partner[b] >= 0;
      direct -= laplacian_weight(c.list.F[k], c.list.r2[k], eta2, dr * dr, 1.0 / rho) * (s.p[a] - s.p[b]);
    }
    worst = std::max(worst, std::fabs(assembled - direct) / (std::fabs(direct) + 1.0));
    ++checked;
  }
  EXPECT_GT(checked, 50);
  EXPECT_GT(with_partner, 100);
  EXPECT_LT(worst, 1e-10);
}
