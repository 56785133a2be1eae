// The drag across adaptation steps (refinement.resampling = 'projected'): a graded Re = 100
// square, D/5 far away and D/20 at the body in a channel 15 D long, 300 steps from the
// Poiseuille start. Particles cross the zone faces from the first step, so about one step in
// twenty splits or merges. The step-to-step jump of the drag, |Cd_n - (Cd_(n-1) + Cd_(n+1)) / 2|,
// must be no larger at those steps than between them: a projection that took more than the
// resampling's own change of div u (the divergence the faces carry between adaptations has a
// net sign) moved that volume from the split faces to the merge faces and the step's pressure
// back again, and the drag fell by more than a quarter at every adaptation step on the D/80
// square (doc/refinement.md, "Resampling the velocity").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "input/parameters.hpp"
#include "parallel/domain_decomposition.hpp"
#include "time/simulation.hpp"

using namespace isph;

namespace {
double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
}  // namespace

TEST(Adaptation, DragJumpsNoMoreAtAdaptationStepsThanBetweenThem) {
  const std::vector<std::string> keys = {
      "geometry.dr=0.2",            "geometry.downstream_length=12",  "refinement.levels=2",
      "refinement.level1_x_min=-2.2", "refinement.level1_x_max=4.0",  "refinement.level1_y_min=-1.5",
      "refinement.level1_y_max=1.5",  "refinement.level2_x_min=-1.0", "refinement.level2_x_max=1.6",
      "refinement.level2_y_min=-1.0", "refinement.level2_y_max=1.0",  "refinement.level3_x_min=0",
      "refinement.level3_x_max=0",    "refinement.level3_y_min=0",    "refinement.level3_y_max=0",
      "time.initial_velocity=poiseuille", "refinement.strays=wait"};  // the resampling alone
  Simulation sim(load_parameters(ISPH_SOURCE_DIR "/input/square_re100_graded.nml", keys), MPI_COMM_WORLD);
  std::vector<double> cd;
  std::vector<bool> adapted;
  for (int step = 0; step < 300; ++step) {
    const auto problem = sim.step();
    ASSERT_FALSE(problem.has_value()) << *problem;
    cd.push_back(sim.last_step().body_coefficients.x());
    adapted.push_back(sim.last_step().splits + sim.last_step().merges > 0);
  }
  std::vector<double> at, between;
  for (std::size_t n = 10; n + 1 < cd.size(); ++n)  // after the start's first steps
    (adapted[n] ? at : between).push_back(std::fabs(cd[n] - 0.5 * (cd[n - 1] + cd[n + 1])));
  ASSERT_GE(at.size(), 10u);
  const double at_median = median(at), between_median = median(between);
  std::printf("Graded square, drag jump over steps 11-299: at the %zu adaptation steps median %.4f, largest %.4f; "
              "between them median %.4f, largest %.4f\n",
              at.size(), at_median, *std::max_element(at.begin(), at.end()), between_median,
              *std::max_element(between.begin(), between.end()));
  // Measured median 0.073 at the adaptation steps against 0.050 between; with the projection
  // of div u^n itself near the new particles (a build of 8300f1d), 0.66 against 0.055
  // (doc/refinement.md, "Resampling the velocity", names the command).
  EXPECT_LT(at_median, 2.0 * between_median);
}

// Fine particles among coarse ones: with refinement.strays = 'wait' a stray of the finest
// level can ride far from its zone, as a lone D/80 particle did among D/10 and D/20 ones at
// the D/20 zone's downstream face of the Re = 100 square (doc/refinement.md, "A stray can end
// a run"). Poiseuille flow at Re = 100 in a channel 2 high, D/10 far away, D/20, D/40 and D/80
// zones at x = 0.4-2.0, 0.8-1.6 and 1.0-1.4; fine particles (level, offset from (x0, y0)) placed
// at the start with the analytic velocity, 500 steps. Returns the largest over the run and
// the placed particles of their speed relative to the analytic profile,
// |u_a - u_exact(y_a)| / (1.5 U0).
namespace {
struct FineParticle {
  int level;
  double dx, dy;
};

double placed_fine_particles_slip(const std::vector<FineParticle>& placed, double x0, double y0) {
  const std::vector<std::string> keys = {
      "geometry.body=none", "geometry.channel_height=2", "geometry.upstream_length=0", "geometry.downstream_length=4",
      "geometry.dr=0.1", "geometry.position_noise=0.05", "physics.reynolds=100", "scheme.scheme=modern",
      "time.initial_velocity=poiseuille", "refinement.levels=3", "refinement.strays=wait",
      "refinement.level1_x_min=0.4", "refinement.level1_x_max=2.0", "refinement.level1_y_min=-1",
      "refinement.level1_y_max=1", "refinement.level2_x_min=0.8", "refinement.level2_x_max=1.6",
      "refinement.level2_y_min=-0.6", "refinement.level2_y_max=0.6", "refinement.level3_x_min=1.0",
      "refinement.level3_x_max=1.4", "refinement.level3_y_min=-0.3", "refinement.level3_y_max=0.3"};
  Simulation sim(default_parameters(keys), MPI_COMM_WORLD);
  ParticleStore& s = sim.particles();
  DomainDecomposition& ranks = sim.integrator().decomposition();
  ranks.drop_ghosts(s);  // the placed particles are owned ones: before the ghosts
  std::int64_t largest_id = 0;
  std::size_t coarse = s.size();
  for (std::size_t a = 0; a < s.size(); ++a) {
    largest_id = std::max(largest_id, s.id[a]);
    if (s.kind[a] == Kind::fluid && s.level[a] == 0) coarse = a;
  }
  const std::int64_t first_id = largest_id + 1;
  for (const FineParticle& f : placed) {
    s.append_copy(s, coarse);  // a fluid particle of level 0 made one of level f.level
    const std::size_t b = s.size() - 1;
    const double scale = 1.0 / static_cast<double>(1 << f.level);
    s.x[b] = x0 + f.dx, s.y[b] = y0 + f.dy, s.id[b] = ++largest_id, s.level[b] = static_cast<std::int8_t>(f.level);
    s.h[b] *= scale, s.volume[b] *= scale * scale, s.mass[b] *= scale * scale;
    s.u[b] = 1.5 * (1 - s.y[b] * s.y[b]), s.v[b] = 0;
  }
  ranks.adopt(s);
  double worst = 0;
  for (int step = 0; step < 500; ++step) {
    if (const auto problem = sim.step()) {
      ADD_FAILURE() << *problem;
      return 1e9;
    }
    const ParticleStore& t = sim.particles();
    for (std::size_t a = 0; a < ranks.owned(); ++a)
      if (t.id[a] >= first_id && t.id[a] < first_id + static_cast<std::int64_t>(placed.size()))
        worst = std::max(worst, std::hypot(t.u[a] - 1.5 * (1 - t.y[a] * t.y[a]), t.v[a]) / 1.5);
  }
  return worst;
}
}  // namespace

TEST(Adaptation, FineParticlesAmongCoarseOnesMoveWithTheFlow) {
  // One D/80 particle among D/10 ones, and the blow-up's neighbourhood: the lone D/80 particle
  // with the two D/80 and two D/40 particles within 0.13 D of it (offsets read from that run's
  // restart_last_good.h5) at the D/20 zone's downstream face.
  const double lone = placed_fine_particles_slip({{3, 0, 0}}, 3.05, -0.6);
  const double cluster = placed_fine_particles_slip(
      {{3, 0, 0}, {2, -0.0234, 0.0208}, {3, -0.0302, 0.0532}, {3, 0.0103, 0.0603}, {2, -0.0792, -0.1009}}, 2.02, -0.6);
  std::printf("Fine particles in Poiseuille flow at Re = 100, largest slip over 500 steps / (1.5 U0): one D/80 among "
              "D/10 %.4f; the blow-up's cluster at the D/20 face %.4f\n",
              lone, cluster);
  // Measured 0.0030 and 0.0083: in a steady shear, among a regular coarse lattice, the mixed-h
  // operators carry them with the flow.
  EXPECT_LT(lone, 0.02);
  EXPECT_LT(cluster, 0.02);
}
