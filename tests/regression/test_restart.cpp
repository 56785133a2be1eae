// A run continued from a restart file reproduces the uninterrupted run bit for bit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <map>

#include "io/hdf5_io.hpp"
#include "time/simulation.hpp"

using namespace isph;

namespace {
void check_continued_run_matches_uninterrupted_run(const std::vector<std::string>& extra) {
  // The shipped circle case, shortened; shifting and noise included, the AMG hierarchy reused
  // across steps (and across the re-sorts every 7 steps).
  const std::string input = ISPH_SOURCE_DIR "/input/circle_re20.nml";
  std::vector<std::string> base = {"geometry.downstream_length=5", "time.sort_interval=7",
                                   "ppe.amg_reuse_steps=10"};
  base.insert(base.end(), extra.begin(), extra.end());
  const Parameters p = load_parameters(input, base);
  // The uninterrupted run writes no restart: step 17 is no rebuild step (hierarchies at steps
  // 1, 11, 21, ...), so the continuation must replay from step 11 to solve as it does.
  Simulation straight(p, MPI_COMM_WORLD);
  for (int i = 0; i < 40; ++i) ASSERT_FALSE(straight.step().has_value());

  Simulation first(p, MPI_COMM_WORLD);
  for (int i = 0; i < 17; ++i) ASSERT_FALSE(first.step().has_value());
  // A file of this process's own: tests may run in parallel (ctest -j).
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("isph_test_restart." + std::to_string(::getpid()) + ".h5")).string();
  write_restart(path, first.checkpoint());
  auto with_restart = base;
  with_restart.push_back("restart.file=" + path);
  Simulation second(load_parameters(input, with_restart), MPI_COMM_WORLD);
  EXPECT_EQ(second.step_count(), 17);
  EXPECT_GT(second.replayed_steps(), 0);
  for (int i = 17; i < 40; ++i) ASSERT_FALSE(second.step().has_value());
  std::remove(path.c_str());

  EXPECT_EQ(second.time(), straight.time());
  const auto& a = straight.particles();
  const auto& b = second.particles();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.id[i], b.id[i]);
    ASSERT_EQ(a.x[i], b.x[i]);
    ASSERT_EQ(a.y[i], b.y[i]);
    ASSERT_EQ(a.u[i], b.u[i]);
    ASSERT_EQ(a.v[i], b.v[i]);
    ASSERT_EQ(a.p[i], b.p[i]);
  }
  EXPECT_EQ(second.last_step().body_coefficients.x(), straight.last_step().body_coefficients.x());
}
}  // namespace

TEST(Restart, ContinuedRunMatchesUninterruptedRun) { check_continued_run_matches_uninterrupted_run({}); }

// A graded run (refinement/zones.hpp) whose particles split and merge at the rebuild steps
// before and after the restart: the continuation replays and matches bit for bit.
TEST(Restart, ContinuedGradedRunMatchesUninterruptedRun) {
  check_continued_run_matches_uninterrupted_run(
      {"scheme.shifting=lind2012", "refinement.levels=1", "refinement.level1_x_min=-1.5",
       "refinement.level1_x_max=2", "refinement.level1_y_min=-1.5", "refinement.level1_y_max=1.5"});
}

// The midpoint rule (two pressure solves a step, the AMG hierarchy counted by solves): the
// continuation replays to the restart and matches bit for bit.
TEST(Restart, ContinuedMidpointRunMatchesUninterruptedRun) {
  check_continued_run_matches_uninterrupted_run({"scheme.scheme=modern", "scheme.time_integration=midpoint"});
}
