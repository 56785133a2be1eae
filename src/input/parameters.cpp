#include "input/parameters.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "refinement/zones.hpp"
#include "input/namelist.hpp"

namespace isph {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

using Origin = KeyOrigin;

struct KeySpec {
  std::string group, key, type, default_text, units, doc;
  double min = -inf, max = inf;
  bool min_exclusive = false;
  std::vector<std::string> choices;
  std::function<void(Parameters&, const NamelistEntry&)> assign;
  std::function<std::string(const Parameters&)> print;
  std::string full() const { return group + "." + key; }
};

[[noreturn]] void fail(const NamelistEntry& e, const std::string& message) {
  throw InputError(e.source, e.line, e.group + "." + e.key, message);
}

// A value as quoted in a message: cut short when long (a message never echoes a megabyte).
std::string shown(const std::string& value) {
  constexpr std::size_t longest = 60;
  if (value.size() <= longest) return value;
  return value.substr(0, longest) + "... (" + std::to_string(value.size()) + " characters)";
}

double to_real(const NamelistEntry& e) {
  if (e.quoted) fail(e, "expected a real number, got the string '" + shown(e.value) + "'");
  std::string text = e.value;
  for (char& c : text)
    if (c == 'd' || c == 'D') c = 'e';  // Fortran double-precision exponent
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    fail(e, "expected a real number, got '" + shown(e.value) + "'");
  return v;
}

long to_integer(const NamelistEntry& e) {
  if (e.quoted) fail(e, "expected an integer, got the string '" + shown(e.value) + "'");
  char* end = nullptr;
  const long v = std::strtol(e.value.c_str(), &end, 10);
  if (e.value.empty() || *end != '\0') fail(e, "expected an integer, got '" + shown(e.value) + "'");
  return v;
}

bool to_logical(const NamelistEntry& e) {
  std::string v;
  for (char c : e.value) v += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (!e.quoted) {
    if (v == ".true." || v == "t" || v == ".t." || v == "true") return true;
    if (v == ".false." || v == "f" || v == ".f." || v == "false") return false;
  }
  fail(e, "expected a logical (.true. or .false.), got '" + shown(e.value) + "'");
}

std::string format_real(double v) {
  std::ostringstream out;
  out << std::setprecision(15) << v;
  std::string s = out.str();
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

void check_range(const KeySpec& spec, const NamelistEntry& e, double v) {
  const bool low = spec.min_exclusive ? v <= spec.min : v < spec.min;
  if (low || v > spec.max) {
    std::ostringstream msg;
    msg << "value " << shown(e.value) << " out of range: must be " << (spec.min_exclusive ? "> " : ">= ")
        << spec.min;
    if (spec.max < inf) msg << " and <= " << spec.max;
    fail(e, msg.str());
  }
}

template <class Section>
KeySpec real_key(std::string group, std::string key, Section Parameters::*section,
                 double Section::*field, double def, double min, double max, bool min_exclusive,
                 std::string units, std::string doc) {
  KeySpec spec{group, key, "real", format_real(def), units, doc, min, max, min_exclusive, {}, {}, {}};
  spec.assign = [=](Parameters& p, const NamelistEntry& e) {
    const double v = to_real(e);
    check_range(spec, e, v);
    (p.*section).*field = v;
  };
  spec.print = [=](const Parameters& p) { return format_real((p.*section).*field); };
  return spec;
}

template <class Section, class Int>
KeySpec integer_key(std::string group, std::string key, Section Parameters::*section,
                    Int Section::*field, long def, double min, double max, std::string units,
                    std::string doc) {
  KeySpec spec{group, key, "integer", std::to_string(def), units, doc, min, max, false, {}, {}, {}};
  spec.assign = [=](Parameters& p, const NamelistEntry& e) {
    const long v = to_integer(e);
    check_range(spec, e, static_cast<double>(v));
    (p.*section).*field = static_cast<Int>(v);
  };
  spec.print = [=](const Parameters& p) { return std::to_string((p.*section).*field); };
  return spec;
}

template <class Section>
KeySpec logical_key(std::string group, std::string key, Section Parameters::*section,
                    bool Section::*field, bool def, std::string doc) {
  KeySpec spec{group, key, "logical", def ? ".true." : ".false.", "", doc, -inf, inf, false, {},
               {}, {}};
  spec.assign = [=](Parameters& p, const NamelistEntry& e) { (p.*section).*field = to_logical(e); };
  spec.print = [=](const Parameters& p) { return (p.*section).*field ? ".true." : ".false."; };
  return spec;
}

// A free text value (a path): taken as written.
template <class Section>
KeySpec string_key(std::string group, std::string key, Section Parameters::*section,
                   std::string Section::*field, std::string def, std::string doc) {
  KeySpec spec{group, key, "string", "'" + def + "'", "", doc, -inf, inf, false, {}, {}, {}};
  spec.assign = [=](Parameters& p, const NamelistEntry& e) {
    for (char c : e.value)
      if (static_cast<unsigned char>(c) < 0x20) fail(e, "a control character (line break, tab) in the string");
    (p.*section).*field = e.value;
  };
  // Quoted as the reader reads it back: a quote inside is doubled.
  spec.print = [=](const Parameters& p) {
    std::string quoted = "'";
    for (char c : (p.*section).*field) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    return quoted + "'";
  };
  return spec;
}

// A choice option: the text must name one of the enum's values (input/options.hpp); the
// structure holds the enum.
template <class Section, class E>
KeySpec enum_key(std::string group, std::string key, Section Parameters::*section,
                 E Section::*field, E def, std::string doc) {
  std::vector<std::string> choices;
  for (const auto& [name, value] : OptionNames<E>::list) choices.emplace_back(name);
  KeySpec spec{group, key, "string", std::string("'").append(option_name(def)).append("'"), "", doc, -inf, inf, false,
               choices, {}, {}};
  spec.assign = [=](Parameters& p, const NamelistEntry& e) {
    std::string v = e.value;
    for (char& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!option_from_name(v, (p.*section).*field)) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "'" : ", '") + c + "'";
      fail(e, "'" + shown(e.value) + "' is not one of " + list);
    }
  };
  spec.print = [=](const Parameters& p) { return std::string("'").append(option_name((p.*section).*field)).append("'"); };
  return spec;
}

// &refinement: the number of zones and one rectangle per level (level1_x_min ... level4_y_max).
void append_refinement_keys(std::vector<KeySpec>& t) {
  using P = Parameters;
  t.push_back(integer_key("refinement", "levels", &P::refinement, &RefinementParams::levels, 0, 0,
                          max_refinement_levels, "",
                          "refinement zones, each halving the spacing of the one around it: zone l "
                          "has spacing dr / 2^l (0: dr everywhere)"));
  t.push_back(enum_key("refinement", "plates", &P::refinement, &RefinementParams::plates, PlateResolution::coarse,
                       "the plates under a zone that reaches them: 'coarse' (dr, as everywhere else) or "
                       "'graded' (the zone's spacing, with the coarser dummy rows below; the wall's "
                       "half cell then shrinks with the spacing, doc/refinement.md)"));
  t.push_back(enum_key("refinement", "resampling", &P::refinement, &RefinementParams::resampling, Resampling::projected,
                       "the velocity across splits and merges: 'projected' (daughters on the parent's "
                       "linear velocity field, then the change the splits and merges made to div u "
                       "projected out before the step) or 'plain' (the parent's velocity; the step's own projection removes "
                       "the divergence, with a pressure pulse; doc/refinement.md)"));
  t.push_back(enum_key("refinement", "strays", &P::refinement, &RefinementParams::strays, StrayRule::wait,
                       "a fine particle more than two coarse spacings out of its zone with no three "
                       "others of its level within two to merge with: 'wait' (it rides on, fine, until "
                       "partners come) or 'absorb' (its mass, volume and momentum go to the three coarser "
                       "fluid particles around it, in the shares that keep the centroid; doc/refinement.md)"));
  const std::pair<const char*, double RefinementBox::*> sides[] = {
      {"x_min", &RefinementBox::x_min}, {"x_max", &RefinementBox::x_max},
      {"y_min", &RefinementBox::y_min}, {"y_max", &RefinementBox::y_max}};
  for (int l = 1; l <= max_refinement_levels; ++l) {
    for (const auto& [side, member] : sides) {
      KeySpec spec{"refinement", "level" + std::to_string(l) + "_" + side, "real", "0.0", "length",
                   std::string("zone ") + std::to_string(l) + " rectangle, " + side +
                       " (body centre at the origin; faces on the lattice of zone " +
                       std::to_string(l - 1) + ")",
                   -inf, inf, false, {}, {}, {}};
      const int index = l - 1;
      const auto field = member;
      spec.assign = [index, field](Parameters& p, const NamelistEntry& e) {
        p.refinement.box[index].*field = to_real(e);
      };
      spec.print = [index, field](const Parameters& p) { return format_real(p.refinement.box[index].*field); };
      t.push_back(spec);
    }
  }
}

// Every key isph reads. Order here is the order of --help and of parameters.nml.
const std::vector<KeySpec>& key_table() {
  using P = Parameters;
  static const std::vector<KeySpec> table = [] {
  std::vector<KeySpec> t = {
      enum_key("geometry", "body", &P::geometry, &GeometryParams::body, BodyShape::circle, "bluff body centred at the origin"),
      real_key("geometry", "diameter", &P::geometry, &GeometryParams::diameter, 1.0, 0, inf, true,
               "length", "body diameter or square side D"),
      real_key("geometry", "channel_height", &P::geometry, &GeometryParams::channel_height, 5.0, 0,
               inf, true, "length", "distance H between the plates (y = -H/2, +H/2)"),
      real_key("geometry", "upstream_length", &P::geometry, &GeometryParams::upstream_length, 3.0,
               0, inf, false, "length", "periodic domain starts at x = -upstream_length"),
      real_key("geometry", "downstream_length", &P::geometry, &GeometryParams::downstream_length,
               28.0, 0, inf, true, "length", "periodic domain ends at x = L_D"),
      real_key("geometry", "dr", &P::geometry, &GeometryParams::dr, 0.1, 0, inf, true, "length",
               "initial particle spacing; H, upstream_length and the domain length must be multiples"),
      integer_key("geometry", "wall_layers", &P::geometry, &GeometryParams::wall_layers, 4, 1, 10,
                  "", "dummy particle layers behind each wall's edge layer (paper: 4)"),
      enum_key("geometry", "wall_layout", &P::geometry, &GeometryParams::wall_layout, WallLayout::on_surface,
               "the first wall layer (edge particles) on the plates' and body's surfaces, the "
               "first fluid row one spacing off ('on_surface', the paper), or half a spacing behind "
               "them with the fluid on the cell centres up to the surfaces ('half_spacing'; a "
               "graded plate then continues its zone's lattice)"),
      real_key("geometry", "fluid_clearance", &P::geometry, &GeometryParams::fluid_clearance, 0.5,
               0, 1.5, false, "dr", "lattice points nearer the body's first wall layer than this are not fluid"),
      real_key("geometry", "position_noise", &P::geometry, &GeometryParams::position_noise, 0.0, 0,
               0.3, false, "dr",
               "fluid particles start displaced by a random vector of up to this length (seed "
               "geometry.position_noise_seed): breaks the exact mirror symmetry of the lattice"),
      integer_key("geometry", "position_noise_seed", &P::geometry, &GeometryParams::position_noise_seed,
                  20070101, 0, 1e9, "",
                  "seed of geometry.position_noise's random draws: each seed is one start disorder, "
                  "the same seed the same start"),
  };
  append_refinement_keys(t);
  t.insert(t.end(), {
      real_key("physics", "reynolds", &P::physics, &PhysicsParams::reynolds, 20.0, 0, inf, true, "",
               "Re = U0 D / nu"),
      real_key("physics", "bulk_velocity", &P::physics, &PhysicsParams::bulk_velocity, 1.0, 0, inf,
               true, "length/time", "U0 = Q/H held by the driving force"),
      real_key("physics", "density", &P::physics, &PhysicsParams::density, 1.0, 0, inf, true,
               "mass/length^2", "fluid density rho"),
      real_key("physics", "gravity_y", &P::physics, &PhysicsParams::gravity_y, 0.0, -inf, inf, false,
               "length/time^2", "a uniform body force on the fluid along y (gravity; the cases have none)"),
      enum_key("scheme", "scheme", &P::scheme, &SchemeParams::scheme, SchemePreset::lee2007,
                 "'lee2007': the paper's projection scheme with the defaults below; 'modern': the "
                 "same projection with the preset of doc/design.md \"The modern scheme\" for every "
                 "scheme key the input does not set itself"),
      enum_key("scheme", "kernel", &P::scheme, &SchemeParams::kernel, KernelType::quintic,
                 "quintic spline (support 3h), cubic spline or Wendland C2 (support 2h)"),
      real_key("scheme", "h_over_dr", &P::scheme, &SchemeParams::h_over_dr, 1.3, 0.5, 3.0, false,
               "", "smoothing length h over dr; the support must fit in the wall layers"),
      enum_key("scheme", "viscous", &P::scheme, &SchemeParams::viscous, ViscousForm::monaghan, "viscous term: Monaghan (1992) or Morris et al. (1997)"),
      enum_key("scheme", "viscous_correction", &P::scheme, &SchemeParams::viscous_correction,
               ViscousCorrection::graded_only,
               "the viscous sum corrected for linear and quadratic fields (Fatehi & Manzari 2011): "
               "'graded_only' (runs with &refinement zones, where the plain sum fails at zone faces) "
               "or 'always'"),
      enum_key("scheme", "wall_pressure", &P::scheme, &SchemeParams::wall_pressure, WallPressure::copy_normal,
                 "dummy pressure: the edge particle's ('copy_normal', the paper's literal rule, "
                 "dp/dn = 0), plus rho F_e . (r_dummy - r_edge) ('body_force', dp/dn = rho F_e . n), "
                 "or every wall particle's from the fluid around it with the body force, Adami et "
                 "al. (2012) Eq. 27 ('extrapolated', solved with the PPE)"),
      enum_key("scheme", "dummy_pressure_point", &P::scheme, &SchemeParams::dummy_pressure_point, DummyPressurePoint::nearest_edge,
                 "where on the wall a dummy takes the pressure the wall_pressure rule starts from: "
                 "its owner, the edge particle nearest the foot of its normal (the paper), or the "
                 "foot point itself, interpolated between the two edge particles around it "
                 "(differs on the circle only)"),
      enum_key("scheme", "wall_velocity", &P::scheme, &SchemeParams::wall_velocity, WallVelocity::zero,
                 "wall velocity in the viscous term: zero (the paper) or the fluid velocity "
                 "mirrored through the wall, Adami et al. (2012) Eqs. 22-23"),
      enum_key("scheme", "gradient_correction", &P::scheme, &SchemeParams::gradient_correction, Correction::none,
                 "kernel gradient correction of the pressure gradient and the divergence: none "
                 "(the paper), the renormalisation matrix (Bonet & Lok 1999), or 'zero_sum', "
                 "Bonet & Lok's mixed correction: the Shepard-corrected gradient renormalised, whose "
                 "sum over a support vanishes, so a particle's own velocity and pressure do not "
                 "enter its divergence and gradient (a fine stray among coarse particles)"),
      enum_key("scheme", "laplacian_correction", &P::scheme, &SchemeParams::laplacian_correction, LaplacianCorrection::none,
                 "PPE Laplacian (Eq. 13): as published, or with the renormalised kernel gradient"),
      enum_key("scheme", "pressure_gradient", &P::scheme, &SchemeParams::pressure_gradient, GradientForm::symmetric,
                 "pressure gradient: Eq. 10, sum V (p_a + p_b) grad W, or sum V (p_b - p_a) grad W"),
      enum_key("scheme", "pressure_level", &P::scheme, &SchemeParams::pressure_level, PressureLevel::minimum_zero,
                 "free level of the periodic closed problem: lowest pressure 0 (keeps the "
                 "symmetric gradient, Eq. 10, repulsive) or 0 at a plate particle mid-channel"),
      real_key("scheme", "eta2_factor", &P::scheme, &SchemeParams::eta2_factor, 0.01, 0, 1, true,
               "", "eta^2 = eta2_factor h^2 in the viscous and Laplacian denominators"),
      enum_key("scheme", "shifting", &P::scheme, &SchemeParams::shifting, ShiftingLaw::none,
                 "particle shifting after the move: none (the paper), Xu, Stansby & Laurence "
                 "(2009) or the Fickian law of Lind et al. (2012)"),
      real_key("scheme", "shifting_coefficient", &P::scheme, &SchemeParams::shifting_coefficient,
               0.04, 0, 1, false, "", "C in Xu et al. (2009) Eq. 23 (they use 0.01-0.1)"),
      real_key("scheme", "fickian_coefficient", &P::scheme, &SchemeParams::fickian_coefficient,
               6.0, 0, 100, false, "",
               "A in the Fickian shift D = A h |u| dt (Skillen et al. 2013 use 1-6)"),
      enum_key("scheme", "shifting_gradient", &P::scheme, &SchemeParams::shifting_gradient, ShiftingGradient::plain,
                 "velocity gradient of the shift's Taylor term u += (dr . grad) u: plain, as Xu et "
                 "al. (2009) Eq. 24, or with scheme.gradient_correction (exact for a linear field, "
                 "at a zone face too)"),
      enum_key("scheme", "position_update", &P::scheme, &SchemeParams::position_update, PositionUpdate::new_velocity,
                 "particle move: r += dt u^{n+1} (Eq. 9, the paper) or r += dt (u^n + u^{n+1}) / 2 "
                 "(trapezoidal, as Xu et al. 2009 and Lind et al. 2012)"),
      enum_key("scheme", "divergence_positions", &P::scheme, &SchemeParams::divergence_positions, DivergencePositions::start,
                 "positions the PPE source div u* (Eq. 11) is taken on: r^n (the paper), "
                 "r^n + dt u* / 2 or r^n + dt u*, where the step's velocity takes the particles"),
      enum_key("scheme", "time_integration", &P::scheme, &SchemeParams::time_integration, TimeIntegration::euler,
                 "explicit Euler, one projection per step (Eqs. 5-9, the paper), or the explicit "
                 "midpoint rule: a projected half step to t + dt/2, then the step from t with the "
                 "viscous term, the PPE and the move r += dt u^{n+1/2} at that midpoint (two PPE "
                 "solves a step; a fiftieth of Euler's time error on a smooth channel flow, a "
                 "tenth less with a body: doc/accuracy_studies.md)"),
      real_key("time", "t_end", &P::time, &TimeParams::t_end, 520.0, 0, inf, true, "time",
               "end time (the paper runs to 520)"),
      real_key("time", "cfl", &P::time, &TimeParams::cfl, 0.2, 0, 1, true, "",
               "C_cfl: dt <= C_cfl h / max(max|u|, U0)"),
      real_key("time", "force_coeff", &P::time, &TimeParams::force_coeff, 0.25, 0, 1, true, "",
               "C_f: dt <= C_f sqrt(h / max|f|)"),
      real_key("time", "visc_coeff", &P::time, &TimeParams::visc_coeff, 0.125, 0, 1, true, "",
               "C_nu: dt <= C_nu h^2 / nu"),
      real_key("time", "dt_max", &P::time, &TimeParams::dt_max, 1.0, 0, inf, true, "time",
               "upper bound on dt"),
      enum_key("time", "initial_velocity", &P::time, &TimeParams::initial_velocity, InitialVelocity::poiseuille,
                 "fluid starts with the Poiseuille profile of U0, at rest, or 'interpolated' from "
                 "time.initial_velocity_file"),
      string_key("time", "initial_velocity_file", &P::time, &TimeParams::initial_velocity_file, "",
                 "restart.h5 of a run of the same channel and body at any dr whose fluid velocity "
                 "and pressure start this run (initial_velocity = 'interpolated'; t starts at 0)"),
      real_key("time", "ramp_time", &P::time, &TimeParams::ramp_time, 0.0, 0, inf, false, "time",
               "the bulk velocity target rises as U0 sin^2(pi t / 2 ramp_time) (use with a start "
               "from rest; 0: U0 from the first step)"),
      integer_key("time", "sort_interval", &P::time, &TimeParams::sort_interval, 20, 1, 1e6, "steps",
                  "steps between reorderings of the particles by cell"),
      integer_key("time", "max_steps", &P::time, &TimeParams::max_steps, 0, 0, 1e12, "steps",
                  "stop after this many steps (0: no limit)"),
      real_key("time", "wall_limit", &P::time, &TimeParams::wall_limit, 0.0, 0, inf, false, "s",
               "end the run cleanly (restart, averages, summary) after the step that passes this "
               "much wall-clock time, to continue it later with restart.file (0: no limit)"),
      logical_key("steady", "enabled", &P::steady, &SteadyParams::enabled, true,
                  "stop once Cd, Cl and the bulk velocity are steady"),
      real_key("steady", "window", &P::steady, &SteadyParams::window, 5.0, 0, inf, true, "time",
               "length of each of the two averaging windows compared"),
      real_key("steady", "tolerance", &P::steady, &SteadyParams::tolerance, 1e-3, 0, 1, true, "",
               "steady when successive window means of Cd, Cl (over |Cd|) and U_bulk (over U0) "
               "differ by less than this"),
      real_key("steady", "t_min", &P::steady, &SteadyParams::t_min, 0.0, 0, inf, false, "time",
               "never declare steady before this time"),
      real_key("ppe", "tolerance", &P::ppe, &PpeParams::tolerance, 1e-5, 0, 1, true, "",
               "BiCGSTAB relative residual tolerance"),
      integer_key("ppe", "max_iterations", &P::ppe, &PpeParams::max_iterations, 200, 1, 100000, "",
                  "BiCGSTAB iteration limit (reaching it stops the run)"),
      real_key("ppe", "amg_strong_threshold", &P::ppe, &PpeParams::amg_strong_threshold, 0.25, 0,
               1, true, "", "BoomerAMG strength threshold"),
      integer_key("ppe", "amg_coarsen_type", &P::ppe, &PpeParams::amg_coarsen_type, 10, 0, 22, "",
                  "BoomerAMG coarsening (10 = HMIS)"),
      integer_key("ppe", "amg_interp_type", &P::ppe, &PpeParams::amg_interp_type, 6, 0, 18, "",
                  "BoomerAMG interpolation (6 = extended+i)"),
      integer_key("ppe", "amg_pmax", &P::ppe, &PpeParams::amg_pmax, 4, 0, 100, "",
                  "BoomerAMG interpolation truncation: max elements per row"),
      integer_key("ppe", "amg_aggressive_levels", &P::ppe, &PpeParams::amg_aggressive_levels, 0, 0,
                  20, "", "BoomerAMG levels of aggressive coarsening"),
      integer_key("ppe", "amg_relax_type", &P::ppe, &PpeParams::amg_relax_type, -1, -1, 30, "",
                  "BoomerAMG smoother (-1: hypre's default hybrid Gauss-Seidel; 8: l1 symmetric GS; "
                  "18: l1 Jacobi)"),
      integer_key("ppe", "amg_reuse_steps", &P::ppe, &PpeParams::amg_reuse_steps, 20, 1, 1e6,
                  "steps", "most steps one AMG hierarchy preconditions (1: rebuild every step)"),
      real_key("ppe", "amg_rebuild_factor", &P::ppe, &PpeParams::amg_rebuild_factor, 2.0, 1, inf,
               true, "", "rebuild the AMG hierarchy early once a solve needs more than this many "
               "times the iterations of the solve right after the last rebuild"),
      integer_key("ppe", "projection_sweeps", &P::ppe, &PpeParams::projection_sweeps, 0, 0, 10, "",
                  "further projections of u^{n+1} each step (explicit Euler only): each solves the PPE "
                  "for the divergence u^{n+1} has left and corrects u and p by it, towards the exact "
                  "projection of the SPH divergence and gradient (doc/accuracy_studies.md)"),
      string_key("output", "directory", &P::output, &OutputParams::directory, "",
                 "output folder ('' = runs/<input file name without .nml>)"),
      integer_key("output", "force_interval", &P::output, &OutputParams::force_interval, 1, 1, 1e9,
                  "steps", "steps between rows of forces.csv"),
      real_key("output", "snapshot_interval", &P::output, &OutputParams::snapshot_interval, 0.0, 0,
               inf, false, "time", "time between HDF5 snapshots (0: none)"),
      real_key("output", "restart_interval", &P::output, &OutputParams::restart_interval, 50.0, 0,
               inf, false, "time", "time between restart files (0: only at the end)"),
      real_key("output", "progress_interval", &P::output, &OutputParams::progress_interval, 15.0, 0,
               inf, true, "s", "wall seconds between progress lines on stderr"),
      integer_key("output", "quality_interval", &P::output, &OutputParams::quality_interval, 10, 0,
                  1e9, "steps",
                  "steps between rows of quality.csv: kernel-sum spread, closest spacing, "
                  "divergence of the corrected velocity (0: none)"),
      logical_key("output", "momentum_budget", &P::output, &OutputParams::momentum_budget, true,
                  "report the global momentum budget (driving force vs wall forces)"),
      real_key("stability", "max_speed_factor", &P::stability, &StabilityParams::max_speed_factor,
               20.0, 1, inf, false, "",
               "blow-up when any speed exceeds this times U0"),
      real_key("stability", "penetration_depth", &P::stability, &StabilityParams::penetration_depth,
               0.5, 0, 4, false, "dr",
               "blow-up when a fluid particle is deeper than this inside a plate or the body "
               "(the edge layer sits on the surface; 0.5 dr is halfway to the first dummy layer)"),
      real_key("sampling", "interval", &P::sampling, &SamplingParams::interval, 0.0, 0, inf, false,
               "time", "time between samples of the time-averaged grid fields (0: none)"),
      real_key("sampling", "t_start", &P::sampling, &SamplingParams::t_start, 0.0, 0, inf, false,
               "time", "first sample of the averages (after the start-up transient)"),
      real_key("sampling", "average_window", &P::sampling, &SamplingParams::average_window, 0.0,
               0, inf, false, "time",
               "average over the last this many time units, to within a tenth of it (0: "
               "everything since t_start)"),
      real_key("sampling", "spacing", &P::sampling, &SamplingParams::spacing, 0.0, 0, inf, false,
               "length", "grid spacing of the averaged fields (0: dr); nodes at whole multiples "
               "of it, so the centreline y = 0 and the body centre x = 0 are nodes"),
      real_key("sampling", "x_min", &P::sampling, &SamplingParams::x_min, -2.0, -inf, inf, false,
               "length", "grid start along the channel (body centre at 0; clipped to the domain)"),
      real_key("sampling", "x_max", &P::sampling, &SamplingParams::x_max, 10.0, -inf, inf, false,
               "length", "grid end along the channel (clipped to the domain)"),
      enum_key("sampling", "interpolation", &P::sampling, &SamplingParams::interpolation, Interpolation::mls,
                 "particle-to-grid interpolation: 'mls' (Shepard weights with a linear "
                 "correction, exact for linear fields) or 'shepard' (exact for constants)"),
      string_key("restart", "file", &P::restart, &RestartParams::file, "",
                 "continue from this restart.h5 ('' = fresh start)"),
      real_key("run", "max_memory", &P::run, &RunParams::max_memory, 0.0, 0, inf, false, "MiB",
               "refuse a case whose estimated memory exceeds this (0: the machine's available "
               "memory)"),
      real_key("run", "rebalance_threshold", &P::run, &RunParams::rebalance_threshold, 1.1, 1.0, inf, false, "",
               "with MPI ranks: re-cut the slabs by cost (neighbour pairs) at an AMG rebuild step "
               "when the largest rank's pairs exceed this times the mean (a huge value: never)"),
  });
  return t;
  }();
  return table;
}

const KeySpec* find_key(const std::string& group, const std::string& key) {
  for (const auto& s : key_table())
    if (s.group == group && s.key == key) return &s;
  return nullptr;
}

bool is_group(const std::string& group) {
  for (const auto& s : key_table())
    if (s.group == group) return true;
  return false;
}

void apply(Parameters& p, const NamelistEntry& e, std::map<std::string, Origin>& origins) {
  if (!is_group(e.group))
    throw InputError(e.source, e.line, "", "unknown group '&" + e.group + "'");
  const KeySpec* spec = find_key(e.group, e.key);
  if (!spec) fail(e, "unknown key in group '&" + e.group + "'");
  spec->assign(p, e);
  origins[spec->full()] = {e.source, e.line};
}


// The particles the channel will hold: the fluid and the plates' wall layers along the
// periodic length at spacing dr (the body's layers lie inside the fluid's rectangle).
double estimated_particles(const Parameters& p) {
  if (p.refinement.levels > 0) return estimated_graded_particles(p);
  const auto& g = p.geometry;
  return p.domain_length() * (g.channel_height + 2.0 * g.wall_layers * g.dr) / (g.dr * g.dr);
}

// MemAvailable of /proc/meminfo in MiB (0 where it cannot be read).
double available_memory_mib() {
  std::ifstream in("/proc/meminfo");
  std::string name;
  double kib = 0;
  std::string unit;
  while (in >> name >> kib >> unit)
    if (name == "MemAvailable:") return kib / 1024.0;
  return 0;
}

// Rules that tie keys together, each reported at the key whose value breaks it.
void check_consistency(const Parameters& p) {
  auto broken = [&](const std::string& key, const std::string& message) { p.reject(key, message); };
  const auto& g = p.geometry;
  if (g.dr > g.channel_height) broken("geometry.dr", "exceeds channel_height");
  if (!is_whole_multiple(g.channel_height, g.dr))
    broken("geometry.dr", "channel_height must be a whole number of dr");
  if (!is_whole_multiple(g.upstream_length, g.dr))
    broken("geometry.dr", "upstream_length must be a whole number of dr (the lattice is aligned "
                          "with the body centre)");
  if (!is_whole_multiple(p.domain_length(), g.dr))
    broken("geometry.dr", "upstream_length + downstream_length must be a whole number of dr");
  const double support = kernel_support_over_h(p.scheme.kernel) * p.scheme.h_over_dr;
  if (support > g.wall_layers + 1e-9) {
    std::ostringstream msg;
    msg << "kernel support " << support << " dr exceeds the " << g.wall_layers
        << " dummy layers: wall particles would have truncated support";
    broken("scheme.h_over_dr", msg.str());
  }
  if (p.domain_length() < 3 * support * g.dr)
    broken("geometry.downstream_length", "the periodic domain must span at least three kernel "
                                         "supports");
  if (g.channel_height < 4 * g.dr) broken("geometry.channel_height", "must be at least 4 dr");
  if (g.body != BodyShape::none) {
    if (g.diameter < 2 * g.dr) broken("geometry.diameter", "the body must be at least 2 dr wide");
    if (g.diameter + 4 * g.dr > g.channel_height)
      broken("geometry.diameter", "the body must leave at least 2 dr of fluid above and below it");
    for (const auto& [key, length] : {std::pair{"geometry.upstream_length", g.upstream_length},
                                      std::pair{"geometry.downstream_length", g.downstream_length}})
      if (length < 0.5 * g.diameter + support * g.dr)
        broken(key, "the body must lie inside the periodic domain with a kernel support to spare "
                    "(at least D/2 + " + format_real(support) + " dr)");
  }
  if (g.wall_layout == WallLayout::half_spacing && p.scheme.wall_velocity == WallVelocity::zero)
    broken("geometry.wall_layout", "'half_spacing' puts the edge particles half a spacing behind the surface, "
                                   "where scheme.wall_velocity = 'zero' would hold the no-slip; it needs "
                                   "'extrapolated' (the modern preset's)");
  check_refinement(p);
  if (p.scheme.shifting_gradient == ShiftingGradient::corrected && p.scheme.gradient_correction == Correction::none)
    broken("scheme.shifting_gradient", "'corrected' takes the gradient correction of the operators; "
                                       "scheme.gradient_correction is 'none'");
  if (p.scheme.time_integration == TimeIntegration::midpoint && p.ppe.projection_sweeps > 0)
    broken("ppe.projection_sweeps", "the further projections follow the Euler step; "
                                    "scheme.time_integration = 'midpoint' takes none");
  if (p.scheme.time_integration == TimeIntegration::midpoint &&
      p.scheme.position_update == PositionUpdate::mean_velocity)
    broken("scheme.position_update", "'mean_velocity' is the Euler step's move; "
                                     "time_integration = 'midpoint' moves the particles with u^{n+1/2}");
  if (p.sampling.interval > 0 && p.sampling.x_max <= p.sampling.x_min)
    broken("sampling.x_max", "must exceed sampling.x_min");
  for (const auto& [key, file] : {std::pair{"restart.file", p.restart.file},
                                   std::pair{"time.initial_velocity_file", p.time.initial_velocity_file}}) {
    std::error_code ec;
    if (!file.empty() && std::filesystem::is_directory(file, ec))
      broken(key, "'" + file + "' is a folder, not a restart file");
  }
  if (p.time.initial_velocity == InitialVelocity::interpolated) {
    if (p.time.initial_velocity_file.empty())
      broken("time.initial_velocity", "'interpolated' needs time.initial_velocity_file");
    if (!std::filesystem::is_regular_file(p.time.initial_velocity_file))
      broken("time.initial_velocity_file", "no such file: '" + p.time.initial_velocity_file + "'");
  } else if (!p.time.initial_velocity_file.empty()) {
    broken("time.initial_velocity_file", "is read only with time.initial_velocity = 'interpolated'");
  }
  if (!p.restart.file.empty() && !std::filesystem::is_regular_file(p.restart.file))
    broken("restart.file", "no such file: '" + p.restart.file + "'");
  // Memory, before anything is allocated: the peak per particle measured on one rank at the
  // default kernel support (doc/performance.md, "Memory"), scaled with the neighbours per
  // particle (the support radius squared).
  const double particles = estimated_particles(p);
  const double support_ratio = support / default_support_over_dr;
  const double per_particle_bytes =
      memory_bytes_per_particle +
      (p.scheme.gradient_correction == Correction::zero_sum ? memory_kernel_value_bytes_per_particle : 0.0);
  const double need_mib =
      memory_base_mib + particles * per_particle_bytes * support_ratio * support_ratio / (1024.0 * 1024.0);
  const double limit_mib = p.run.max_memory > 0 ? p.run.max_memory : available_memory_mib();
  if (limit_mib > 0 && need_mib > limit_mib) {
    std::ostringstream msg;
    msg << std::setprecision(3) << "the case needs about " << need_mib << " MiB (" << particles
        << " particles) and " << limit_mib << " MiB is "
        << (p.run.max_memory > 0 ? "allowed (run.max_memory)" : "available (MemAvailable; run.max_memory sets the limit)");
    broken("geometry.dr", msg.str());
  }
}

// scheme = 'modern': the combination the accuracy study chose (doc/design.md, "The modern scheme";
// doc/accuracy_studies.md has the measurements behind each entry). Keys the input sets itself keep its values.
void apply_modern_preset(Parameters& p, std::map<std::string, Origin>& origins) {
  static const std::vector<std::pair<std::string, std::string>> preset = {
      {"pressure_gradient", "difference"},
      {"gradient_correction", "renormalised"},
      {"laplacian_correction", "renormalised"},
      {"wall_pressure", "body_force"},
      {"shifting", "xu2009"},
      {"divergence_positions", "end"},
      {"dummy_pressure_point", "foot_point"},
      {"wall_velocity", "extrapolated"},
  };
  for (auto [key, value] : preset) {
    if (origins.count("scheme." + key)) continue;
    // Xu et al.'s shifting evens out spacings of one size and drives particles out of a zone
    // of finer ones; the concentration-gradient law keeps a graded set regular
    // (check_refinement).
    if (key == "shifting" && p.refinement.levels > 0) value = "lind2012";
    const KeySpec* spec = find_key("scheme", key);
    spec->assign(p, NamelistEntry{"scheme", key, value, spec->type == "string", "preset 'modern'", 0});
    origins["scheme." + key] = {"preset 'modern'", 0};
  }
}

Parameters defaults() {
  Parameters p{};
  for (const auto& s : key_table()) {
    NamelistEntry e{s.group, s.key, s.default_text, false, "default", 0};
    if (s.type == "string") {
      e.value = s.default_text.substr(1, s.default_text.size() - 2);
      e.quoted = true;
    }
    s.assign(p, e);
  }
  return p;
}

Parameters resolve(const Namelist* file, const std::vector<std::string>& overrides,
                   const std::string& path) {
  Parameters p = defaults();
  std::map<std::string, Origin> origins;
  if (file) {
    for (const auto& g : file->groups)
      if (!is_group(g.name)) throw InputError(g.source, g.line, "", "unknown group '&" + g.name + "'");
    std::set<std::string> seen;
    for (const auto& e : file->entries) {
      if (!seen.insert(e.group + "." + e.key).second) fail(e, "given more than once");
      apply(p, e, origins);
    }
  }
  for (size_t i = 0; i < overrides.size(); ++i)
    apply(p, parse_override(overrides[i], static_cast<int>(i) + 1), origins);
  if (p.scheme.scheme == SchemePreset::modern) apply_modern_preset(p, origins);
  p.input_path = path;
  if (p.output.directory.empty()) {
    const std::string stem = path.empty() ? "default" : std::filesystem::path(path).stem().string();
    p.output.directory = "runs/" + stem;
  }
  p.origins = std::move(origins);
  check_consistency(p);
  return p;
}

}  // namespace

void Parameters::reject(const std::string& key, const std::string& message) const {
  auto it = origins.find(key);
  const KeyOrigin o = it == origins.end() ? KeyOrigin{} : it->second;
  throw InputError(o.source, o.line, key, message);
}

// n dr equals `length` to a few roundings of the length itself (a tolerance that does not grow
// with n, so a spacing off by one part in a million is refused however fine it is; n = 0 only
// for a length of 0).
bool is_whole_multiple(double length, double dr) {
  const double n = std::round(length / dr);
  return std::fabs(n * dr - length) <= 1e-12 * std::fabs(length);
}

double kernel_support_over_h(KernelType kernel) {
  switch (kernel) {
    case KernelType::quintic: return 3.0;
    case KernelType::cubic:
    case KernelType::wendland2: return 2.0;
  }
  return 3.0;
}

Parameters load_parameters(const std::string& path, const std::vector<std::string>& overrides) {
  const Namelist nml = read_namelist_file(path);
  return resolve(&nml, overrides, path);
}

Parameters parse_parameters(const std::string& text, const std::string& source) {
  const Namelist nml = parse_namelist(text, source);
  return resolve(&nml, {}, source);
}

Parameters load_run_parameters(const std::string& run_dir) {
  return load_parameters(run_dir + "/parameters.nml",
                         {"restart.file=", "time.initial_velocity=poiseuille", "time.initial_velocity_file="});
}

Parameters default_parameters(const std::vector<std::string>& overrides) {
  return resolve(nullptr, overrides, "");
}

void write_parameters(std::ostream& out, const Parameters& p) {
  std::string group;
  for (const auto& s : key_table()) {
    if (s.group != group) {
      if (!group.empty()) out << "/\n\n";
      group = s.group;
      out << "&" << group << "\n";
    }
    out << "  " << std::left << std::setw(22) << s.key << " = " << s.print(p) << "\n";
  }
  out << "/\n";
}

void print_key_reference(std::ostream& out) {
  std::string group;
  for (const auto& s : key_table()) {
    if (s.group != group) {
      group = s.group;
      out << "\n&" << group << "\n";
    }
    out << "  " << s.key << " (" << s.type;
    if (!s.units.empty()) out << ", " << s.units;
    out << ") default " << s.default_text;
    if (!s.choices.empty()) {
      out << ", one of";
      for (const auto& c : s.choices) out << " '" << c << "'";
    }
    if (s.min > -inf || s.max < inf) {
      out << ", " << (s.min_exclusive ? "> " : ">= ") << s.min;
      if (s.max < inf) out << ", <= " << s.max;
    }
    out << "\n      " << s.doc << "\n";
  }
}

}  // namespace isph
