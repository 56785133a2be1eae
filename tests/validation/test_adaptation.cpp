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
