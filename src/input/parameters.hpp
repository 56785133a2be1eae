// The run's parameters: one table of every namelist key (type, default, range, units, doc),
// the typed structure the solver reads, and the checks that tie keys together.
#pragma once
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "input/options.hpp"

namespace isph {

struct GeometryParams {
  BodyShape body;
  double diameter;           // D [length]
  double channel_height;     // H, plates at y = -H/2, +H/2 [length]
  double upstream_length;    // periodic x from -upstream_length ... [length]
  double downstream_length;  // ... to +downstream_length (L_D) [length]
  double dr;                 // initial lattice spacing [length]
  int wall_layers;           // dummy layers behind each edge layer
  WallLayout wall_layout;    // the first wall layer on the surface or half a spacing behind it
  double fluid_clearance;    // lattice points closer than this (in dr) to the body are dropped
  double position_noise;     // fluid positions perturbed uniformly by up to this (in dr)
  long position_noise_seed;  // the noise's random sequence: one start disorder per seed
};

/// The first wall layer's depth behind its surface, and the fluid lattice's offset from the
/// plates and from x = -upstream_length, in the spacing: 0 on the surface, 1/2 half a spacing
/// behind it (the lattice at cell centres).
inline double wall_inset_over_spacing(const GeometryParams& g) {
  return g.wall_layout == WallLayout::half_spacing ? 0.5 : 0.0;
}

struct PhysicsParams {
  double reynolds;       // Re = U0 D / nu
  double bulk_velocity;  // U0 = Q/H [length/time]
  double density;        // rho [mass/length^2]
  double gravity_y;      // g_y, a body force on the fluid along y [length/time^2] (0: none)
};

struct SchemeParams {
  SchemePreset scheme;        // the paper's or 'modern' (a preset of the keys below)
  KernelType kernel;
  double h_over_dr;           // smoothing length over dr
  ViscousForm viscous;
  ViscousCorrection viscous_correction;
  WallPressure wall_pressure;
  DummyPressurePoint dummy_pressure_point;
  WallVelocity wall_velocity;  // viscous term's wall velocity
  Correction gradient_correction;   // gradient and divergence
  LaplacianCorrection laplacian_correction;  // PPE Laplacian
  PressureLevel pressure_level;
  GradientForm pressure_gradient;
  double eta2_factor;         // eta^2 = eta2_factor h^2
  ShiftingLaw shifting;
  double shifting_coefficient;  // C of Xu et al. (2009)
  double fickian_coefficient;   // A of the Fickian law, D = A h |u| dt
  ShiftingGradient shifting_gradient;  // of the shift's Taylor term
  PositionUpdate position_update;
  DivergencePositions divergence_positions;
  TimeIntegration time_integration;
};

// Where a key's value came from, for messages about rules between keys.
struct KeyOrigin {
  std::string source = "default";
  int line = 0;
};

struct TimeParams {
  double t_end;
  double cfl;          // C_cfl in dt <= C_cfl h / max|u|
  double force_coeff;  // C_f in dt <= C_f sqrt(h / max|f|)
  double visc_coeff;   // C_nu in dt <= C_nu h^2 / nu
  double dt_max;
  InitialVelocity initial_velocity;
  std::string initial_velocity_file;  // restart.h5 the 'interpolated' start reads
  double ramp_time;              // bulk velocity ramps from 0 to U0 over this time (rest start)
  int sort_interval;             // steps between cell sorts of the particle store
  long max_steps;                // 0: no limit
  double wall_limit;             // seconds of wall time after which the run ends cleanly; 0: none
};

struct SteadyParams {
  bool enabled;
  double window;     // time units per averaging window
  double tolerance;  // relative change of window means
  double t_min;      // never stop before this time
};

struct PpeParams {
  double tolerance;  // BiCGSTAB relative residual
  int max_iterations;
  double amg_strong_threshold;
  int amg_coarsen_type;
  int amg_interp_type;
  int amg_pmax;
  int amg_aggressive_levels;  // levels of aggressive coarsening
  int amg_relax_type;         // -1: hypre's default smoother
  int amg_reuse_steps;        // most steps one AMG hierarchy serves (1: rebuild every step)
  double amg_rebuild_factor;  // rebuild when iterations exceed this times the post-rebuild count
  int projection_sweeps;      // further projections of u^{n+1} a step (Integrator::sweep_projection)
};

struct OutputParams {
  std::string directory;     // '' = runs/<input file stem>
  int force_interval;        // steps between rows of forces.csv
  double snapshot_interval;  // time units, 0 = none
  double restart_interval;   // time units, 0 = only at the end
  double progress_interval;  // wall seconds between progress lines
  bool momentum_budget;      // also report the global momentum budget
  int quality_interval;      // steps between rows of quality.csv (0: none)
};

struct StabilityParams {
  double max_speed_factor;   // blow-up when max|u| > factor * U0
  double penetration_depth;  // blow-up when a fluid particle is this deep (in dr) inside a wall
};

struct SamplingParams {
  double interval;        // time between samples of the averaged fields (0: no sampling)
  double t_start;         // first sample time
  double average_window;  // average over the last this many time units (0: since t_start)
  double spacing;         // grid spacing in D (0: dr)
  double x_min, x_max;    // grid extent along the channel, body centre at x = 0 [length]
  Interpolation interpolation;
};

struct RestartParams {
  std::string file;  // continue from this restart state ('' = fresh start)
};

// One refinement zone: the rectangle where the particle spacing is that of its level
// (geometry/refinement.hpp), in the channel's coordinates (body centre at the origin).
struct RefinementBox {
  double x_min, x_max, y_min, y_max;  // [length]
};

inline constexpr int max_refinement_levels = 4;

struct RefinementParams {
  int levels;  // zones: 0 = uniform spacing dr everywhere
  // box[l - 1]: where the spacing is dr / 2^l, nested inside box[l - 2]
  RefinementBox box[max_refinement_levels];
  PlateResolution plates;  // the plates' spacing under a zone that reaches them
  Resampling resampling;    // the velocity field across splits and merges
  StrayRule strays;         // fine particles left without a group to merge with
};

struct RunParams {
  double max_memory;  // MiB; a case estimated above it is refused (0: the available memory)
  // MPI slabs are re-cut by cost (pairs) at an AMG rebuild step when the largest rank's pair
  // count over the mean exceeds this (parallel/domain_decomposition.hpp)
  double rebalance_threshold;
};

// The memory estimate of a case (checked before anything is allocated): a base plus a peak per
// particle, measured on one rank with the modern scheme (the heaviest shipped one) at the default
// kernel support (quintic, h = 1.3 dr: support 3.9 dr) for 18,287, 67,481 and 258,413 particles
// (doc/performance.md, "Memory").
inline constexpr double memory_base_mib = 45;
inline constexpr double memory_bytes_per_particle = 6200;
// The kernel value of each pair that the neighbour list holds for 'zero_sum' only: 8 bytes for
// each of the 48 neighbours at the default support.
inline constexpr double memory_kernel_value_bytes_per_particle = 8 * 48;
inline constexpr double default_support_over_dr = 3.9;

struct Parameters {
  GeometryParams geometry;
  PhysicsParams physics;
  SchemeParams scheme;
  TimeParams time;
  SteadyParams steady;
  PpeParams ppe;
  OutputParams output;
  StabilityParams stability;
  SamplingParams sampling;
  RestartParams restart;
  RunParams run;
  RefinementParams refinement;
  std::string input_path;    // the namelist this came from

  double kinematic_viscosity() const {
    return physics.bulk_velocity * geometry.diameter / physics.reynolds;
  }
  double smoothing_length() const { return scheme.h_over_dr * geometry.dr; }
  double domain_length() const { return geometry.upstream_length + geometry.downstream_length; }

  /// Where each key the input set came from (file and line, or command line argument).
  std::map<std::string, KeyOrigin> origins;
  /// Throws InputError at `key`'s origin, for rules checked after reading, e.g. a file the
  /// input names that does not fit the case.
  [[noreturn]] void reject(const std::string& key, const std::string& message) const;
};

/// Reads `path`, applies `overrides` (`group.key=value`), checks every key, type, range and
/// consistency rule. Throws InputError naming source, line and key.
Parameters load_parameters(const std::string& path, const std::vector<std::string>& overrides);

/// The same for namelist text (`source` names it in messages), with no overrides.
Parameters parse_parameters(const std::string& text, const std::string& source);

/// The parameters a finished or running run recorded (RUN_DIR/parameters.nml), for the
/// post-processing: the files the run started from (restart.file, time.initial_velocity_file)
/// are not needed, so they are not looked for (they may lie elsewhere or be gone).
Parameters load_run_parameters(const std::string& run_dir);

/// Parameters with every key at its default (for tests), then `overrides` applied.
Parameters default_parameters(const std::vector<std::string>& overrides = {});

/// Writes every key with its resolved value as a namelist (defaults included).
void write_parameters(std::ostream& out, const Parameters& p);

/// The key reference printed by `isph --help`.
void print_key_reference(std::ostream& out);

/// Whether `length` is a whole number of `dr`.
bool is_whole_multiple(double length, double dr);

/// Support radius of the kernel in units of h.
double kernel_support_over_h(KernelType kernel);

}  // namespace isph
