// The start from another run's state (time/initial_field): a coarse run's fluid velocity is
// carried onto a finer lattice of the same channel, and a file of another channel or body is
// refused as an input error naming time.initial_velocity_file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "input/namelist.hpp"
#include "io/hdf5_io.hpp"
#include "time/initial_field.hpp"

using namespace isph;

namespace {
const std::vector<std::string> short_channel = {"geometry.body=circle", "geometry.upstream_length=3",
                                                "geometry.downstream_length=5",
                                                "geometry.position_noise=0"};

Parameters case_with(std::vector<std::string> keys, const std::string& source_file = "") {
  std::vector<std::string> all = short_channel;
  all.insert(all.end(), keys.begin(), keys.end());
  if (!source_file.empty()) {
    all.push_back("time.initial_velocity=interpolated");
    all.push_back("time.initial_velocity_file=" + source_file);
  }
  return default_parameters(all);
}

// Linear in y (periodic in x, so the minimum-image wrap keeps it linear): the moving-least-
// squares interpolation reproduces it exactly wherever the fit is well posed.
double u_field(double y) { return 0.4 + 0.3 * y; }
double v_field(double y) { return -0.1 + 0.05 * y; }

// A coarse (dr = 0.1 D) state of the short channel with the linear field on its fluid.
std::string write_coarse_state(const std::string& name, std::vector<std::string> keys = {}) {
  keys.push_back("geometry.dr=0.1");
  const Parameters coarse = case_with(keys);
  RestartState st;
  st.particles = build_channel(coarse).particles;
  ParticleStore& s = st.particles;
  for (std::size_t a = 0; a < s.size(); ++a) {
    const bool fluid = s.kind[a] == Kind::fluid;
    s.u[a] = fluid ? u_field(s.y[a]) : 0.0;
    s.v[a] = fluid ? v_field(s.y[a]) : 0.0;
    s.p[a] = fluid ? 2.0 * s.y[a] : 0.0;
  }
  st.step_state.time = 12.5;
  st.step_state.body_force = 0.0123;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("isph_test_initial_" + name + "." + std::to_string(::getpid()) + ".h5")).string();
  write_restart(path, st);
  return path;
}

std::string rejection(const std::string& source, std::vector<std::string> keys) {
  keys.push_back("geometry.dr=0.05");
  const Parameters fine = case_with(keys, source);
  Channel channel = build_channel(fine);
  try {
    interpolate_initial_field(source, fine, channel);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(InitialField, CoarseLinearFieldIsReproducedOnAFinerLattice) {
  const std::string source = write_coarse_state("linear");
  const Parameters fine = case_with({"geometry.dr=0.05"}, source);
  Channel channel = build_channel(fine);
  const InitialField field = interpolate_initial_field(source, fine, channel);
  std::remove(source.c_str());
  EXPECT_DOUBLE_EQ(field.source_dr, 0.1);
  EXPECT_DOUBLE_EQ(field.source_time, 12.5);
  EXPECT_DOUBLE_EQ(field.body_force, 0.0123);
  EXPECT_EQ(field.at_rest, 0u);
  const ParticleStore& s = channel.particles;
  EXPECT_EQ(field.interpolated, s.count(Kind::fluid));
  // Away from the walls (beyond the coarse kernel's support, 3 x 1.3 x 0.1) exact; next to
  // them the one-sided fit, or its Shepard fallback, within a fraction of the coarse spacing.
  const double support = 0.39;
  double interior_error = 0, near_wall_error = 0;
  std::size_t interior = 0;
  for (std::size_t a = 0; a < s.size(); ++a) {
    if (s.kind[a] != Kind::fluid) {
      EXPECT_EQ(s.u[a], 0.0);
      EXPECT_EQ(s.v[a], 0.0);
      continue;
    }
    double wall_distance = 1e300;
    for (Wall w : {Wall::bottom_plate, Wall::top_plate, Wall::body})
      wall_distance = std::min(wall_distance, channel.distance_to_wall(w, s.x[a], s.y[a]));
    const double error = std::max(std::fabs(s.u[a] - u_field(s.y[a])), std::fabs(s.v[a] - v_field(s.y[a])));
    if (wall_distance > support) {
      interior_error = std::max(interior_error, error);
      ++interior;
    } else {
      near_wall_error = std::max(near_wall_error, error);
    }
  }
  EXPECT_GT(interior, s.count(Kind::fluid) / 2);
  EXPECT_LT(interior_error, 1e-9);
  EXPECT_LT(near_wall_error, 0.3 * 0.1);  // |grad u| = 0.3, offsets below a coarse spacing
}

TEST(InitialField, AFileOfAnotherChannelOrBodyIsAnInputError) {
  const std::string source = write_coarse_state("other");
  struct Case {
    std::vector<std::string> keys;
    const char* expected;
  };
  const Case cases[] = {
      {{"geometry.channel_height=4"}, "channel_height differs"},
      {{"geometry.downstream_length=6"}, "upstream/downstream_length differ"},
      {{"geometry.upstream_length=2"}, "upstream/downstream_length differ"},
      {{"geometry.body=square"}, "body, diameter or position differ"},
      {{"geometry.diameter=0.8"}, "body, diameter or position differ"},
      {{"geometry.body=none"}, "it has a body and this case has none"},
  };
  for (const auto& c : cases) {
    const std::string message = rejection(source, c.keys);
    EXPECT_NE(message.find("key 'time.initial_velocity_file': '" + source + "'"), std::string::npos)
        << c.keys[0] << ": " << message;
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.keys[0] << ": " << message;
  }
  std::remove(source.c_str());

  const std::string text = (std::filesystem::temp_directory_path() /
                            ("isph_test_initial_not_hdf5." + std::to_string(::getpid()) + ".h5")).string();
  std::ofstream(text) << "not a restart file\n";
  EXPECT_NE(rejection(text, {}).find("not a restart file"), std::string::npos);
  std::remove(text.c_str());
}
