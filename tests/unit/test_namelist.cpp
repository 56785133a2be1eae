// Namelist parsing and the key table: every invalid input is reported with file, line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "input/namelist.hpp"
#include "input/parameters.hpp"

using namespace isph;

namespace {

std::string write_case(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("isph_test_" + name + ".nml");
  std::ofstream(path) << text;
  return path.string();
}

// Loads `text` and returns the error message ("" if it loaded).
std::string load_error(const std::string& name, const std::string& text,
                       const std::vector<std::string>& overrides = {}) {
  try {
    load_parameters(write_case(name, text), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Namelist, ParsesGroupsKeysStringsLogicalsAndComments) {
  const Namelist nml = parse_namelist(
      "! a comment\n&geometry body = 'square', dr = 0.05 ! trailing\n/\n"
      "&steady enabled = .false. /\n&output directory = \"out dir\" /\n",
      "x.nml");
  ASSERT_EQ(nml.entries.size(), 4u);
  EXPECT_EQ(nml.entries[0].group, "geometry");
  EXPECT_EQ(nml.entries[0].value, "square");
  EXPECT_TRUE(nml.entries[0].quoted);
  EXPECT_EQ(nml.entries[1].key, "dr");
  EXPECT_EQ(nml.entries[1].line, 2);
  EXPECT_EQ(nml.entries[2].value, ".false.");
  EXPECT_EQ(nml.entries[3].value, "out dir");
}

TEST(Namelist, ResolvesTypedValuesAndOverrides) {
  const auto path = write_case("good", "&geometry\n body = 'square'\n dr = 5d-2\n/\n&steady\n"
                                       " enabled = .false.\n/\n");
  const Parameters p = load_parameters(path, {"time.t_end=5", "scheme.viscous=morris"});
  EXPECT_EQ(option_name(p.geometry.body), "square");
  EXPECT_DOUBLE_EQ(p.geometry.dr, 0.05);
  EXPECT_FALSE(p.steady.enabled);
  EXPECT_DOUBLE_EQ(p.time.t_end, 5.0);
  EXPECT_EQ(option_name(p.scheme.viscous), "morris");
  EXPECT_DOUBLE_EQ(p.kinematic_viscosity(), 1.0 / 20.0);
  EXPECT_EQ(p.output.directory, "runs/isph_test_good");
}

TEST(Namelist, ResolvedParametersReadBackToTheSameValues) {
  const Parameters p = default_parameters({"geometry.body=square", "time.t_end=7.5"});
  std::ostringstream out;
  write_parameters(out, p);
  const Parameters q = load_parameters(write_case("roundtrip", out.str()), {});
  std::ostringstream again;
  write_parameters(again, q);
  EXPECT_EQ(out.str(), again.str());
}

TEST(Namelist, ErrorsNameFileLineAndKey) {
  struct Case {
    const char* name;
    const char* text;
    const char* expected;  // a piece of the message
  };
  const Case cases[] = {
      {"unknown_key", "&geometry\n  body = 'circle'\n  radius = 1.0\n/\n",
       "isph_test_unknown_key.nml:3: key 'geometry.radius': unknown key"},
      {"unknown_group", "&geometry\n/\n&solver\n tol = 1\n/\n",
       "isph_test_unknown_group.nml:3: unknown group '&solver'"},
      {"wrong_type", "&time\n  t_end = 'long'\n/\n",
       "isph_test_wrong_type.nml:2: key 'time.t_end': expected a real number"},
      {"bad_number", "&time\n  t_end = 1.2.3\n/\n", ":2: key 'time.t_end': expected a real number"},
      {"bad_integer", "&time\n  sort_interval = 2.5\n/\n", ":2: key 'time.sort_interval': expected an integer"},
      {"bad_logical", "&steady\n  enabled = yes\n/\n", ":2: key 'steady.enabled': expected a logical"},
      {"out_of_range", "&time\n\n  cfl = -0.1\n/\n", ":3: key 'time.cfl': value -0.1 out of range"},
      {"bad_choice", "&scheme\n kernel = 'gaussian'\n/\n", ":2: key 'scheme.kernel': 'gaussian' is not one of"},
      {"inconsistent", "&scheme\n  h_over_dr = 1.5\n/\n",
       ":2: key 'scheme.h_over_dr': kernel support 4.5 dr exceeds the 4 dummy layers"},
      {"not_multiple", "&geometry\n  dr = 0.07\n/\n", ":2: key 'geometry.dr': channel_height must be"},
      {"duplicate", "&time\n t_end = 1\n t_end = 2\n/\n", ":3: key 'time.t_end': given more than once"},
      {"unterminated", "&geometry\n body = 'circle\n/\n", ":2: key 'geometry.body': unterminated string"},
      {"unclosed", "&geometry\n body = 'circle'\n", "group '&geometry' is not closed"},
      {"no_group", "body = 'circle'\n", ":1: expected a group header"},
      {"missing_restart", "&restart\n file = 'nowhere.h5'\n/\n", ":2: key 'restart.file': no such file"},
      {"interpolated_without_file", "&time\n initial_velocity = 'interpolated'\n/\n",
       ":2: key 'time.initial_velocity': 'interpolated' needs time.initial_velocity_file"},
      {"missing_initial_file", "&time\n initial_velocity = 'interpolated'\n initial_velocity_file = 'nowhere.h5'\n/\n",
       ":3: key 'time.initial_velocity_file': no such file"},
      {"initial_file_unused", "&time\n\n initial_velocity_file = 'nowhere.h5'\n/\n",
       ":3: key 'time.initial_velocity_file': is read only with time.initial_velocity = 'interpolated'"},
      {"taylor_gradient_uncorrected", "&scheme\n shifting = 'xu2009'\n shifting_gradient = 'corrected'\n/\n",
       ":3: key 'scheme.shifting_gradient': 'corrected' takes the gradient correction of the operators"},
  };
  for (const auto& c : cases) {
    const std::string message = load_error(c.name, c.text);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": " << message;
  }
}

TEST(Namelist, OverrideErrorsNameTheArgument) {
  const std::string message = load_error("override", "&time\n/\n", {"time.t_end=5", "time.cfl=2"});
  EXPECT_NE(message.find("command line argument 2: key 'time.cfl': value 2 out of range"),
            std::string::npos) << message;
  EXPECT_NE(load_error("override2", "&time\n/\n", {"t_end5"}).find("expected 'group.key=value'"),
            std::string::npos);
  EXPECT_NE(load_error("override3", "&time\n/\n", {"time.t_stop=5"}).find("unknown key"),
            std::string::npos);
}

TEST(Namelist, UnreadableFileIsAnInputError) {
  try {
    load_parameters("/nonexistent/case.nml", {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/case.nml: cannot open"), std::string::npos);
  }
}

// scheme = 'modern' fills the scheme keys of its preset that the input does not set, and a
// key set in the file or on the command line keeps its value; the resolved parameters (which
// parameters.nml records) read back to the same run.
TEST(Namelist, ModernPresetFillsOnlyKeysTheInputLeavesUnset) {
  const Parameters lee = default_parameters();
  EXPECT_EQ(option_name(lee.scheme.gradient_correction), "none");
  EXPECT_EQ(option_name(lee.scheme.wall_pressure), "copy_normal");
  const Parameters modern = default_parameters({"scheme.scheme=modern"});
  EXPECT_EQ(option_name(modern.scheme.gradient_correction), "renormalised");
  EXPECT_EQ(option_name(modern.scheme.laplacian_correction), "renormalised");
  EXPECT_EQ(option_name(modern.scheme.wall_pressure), "body_force");
  EXPECT_EQ(option_name(modern.scheme.pressure_gradient), "difference");
  EXPECT_EQ(option_name(modern.scheme.shifting), "xu2009");
  EXPECT_EQ(option_name(modern.scheme.divergence_positions), "end");
  EXPECT_EQ(option_name(lee.scheme.divergence_positions), "start");
  EXPECT_EQ(option_name(modern.scheme.dummy_pressure_point), "foot_point");
  EXPECT_EQ(option_name(lee.scheme.dummy_pressure_point), "nearest_edge");
  EXPECT_EQ(option_name(modern.scheme.wall_velocity), "extrapolated");
  EXPECT_EQ(option_name(lee.scheme.wall_velocity), "zero");
  const auto path = write_case("modern", "&scheme\n scheme = 'modern'\n wall_pressure = 'copy_normal'\n/\n");
  const Parameters mixed = load_parameters(path, {"scheme.laplacian_correction=none"});
  EXPECT_EQ(option_name(mixed.scheme.wall_pressure), "copy_normal");
  EXPECT_EQ(option_name(mixed.scheme.laplacian_correction), "none");
  EXPECT_EQ(option_name(mixed.scheme.gradient_correction), "renormalised");
  std::ostringstream out, again;
  write_parameters(out, mixed);
  write_parameters(again, load_parameters(write_case("modern_roundtrip", out.str()), {}));
  EXPECT_EQ(out.str(), again.str());
}
