// The namelist's choice options as types. Each is an enum with one table of its names; the
// namelist reader turns the text into the enum once (input/parameters.cpp), and the solver
// picks its strategies from the enums (a switch in each factory), so no option text is compared
// after the input has been read.
#pragma once
#include <array>
#include <string>
#include <string_view>
#include <utility>

namespace isph {

enum class BodyShape { circle, square, none };
// Where the walls' first layer sits: on the surface (edge particles on it, the first fluid row
// one spacing off; Lee et al. 2007) or half a spacing behind it, the fluid lattice at the
// centres of the cells whose faces are the surfaces (the fluid fills the channel up to them).
enum class WallLayout { on_surface, half_spacing };
enum class SchemePreset { lee2007, modern };
enum class KernelType { quintic, cubic, wendland2 };
enum class ViscousForm { monaghan, morris };
// Where the viscous sum takes its consistency correction (sph/operators.hpp, Fatehi & Manzari
// 2011): on graded runs only (zones present), or on every run.
enum class ViscousCorrection { graded_only, always };
enum class WallPressure { copy_normal, body_force, extrapolated };
enum class DummyPressurePoint { nearest_edge, foot_point };
enum class WallVelocity { zero, extrapolated };
/// Kernel gradient correction of the pressure gradient and the divergence (sph/gradient_correction.hpp).
enum class Correction { none, renormalised, zero_sum };
/// The PPE Laplacian's: as published, or with the renormalised kernel gradient.
enum class LaplacianCorrection { none, renormalised };
enum class PressureLevel { minimum_zero, reference_zero };
/// The two standard forms of the SPH pressure gradient.
enum class GradientForm {
  symmetric,   // Eq. 10: sum_b V (p_a + p_b) grad W; conserves momentum, depends on the level
  difference,  // sum_b V (p_b - p_a) grad W; independent of the level, not pairwise symmetric
};
enum class ShiftingLaw { none, xu2009, lind2012 };
/// The velocity gradient of the shift's Taylor term: plain or with the run's gradient correction.
enum class ShiftingGradient { plain, corrected };
enum class PositionUpdate { new_velocity, mean_velocity };
enum class DivergencePositions { start, midpoint, end };
// One projection per step (Eqs. 5-9, explicit Euler) or the explicit midpoint rule: a half step
// to t + dt/2, then the step from t with the viscous term, the PPE and the move at that midpoint.
enum class TimeIntegration { euler, midpoint };
enum class InitialVelocity { poiseuille, rest, interpolated };
enum class Interpolation { mls, shepard };
enum class PlateResolution { coarse, graded };  // the plates under a refinement zone
// The velocity field across splits and merges: daughters on the parent's linear field and the
// resampled field projected (refinement/split_merge.hpp, Integrator::project_resampled_velocity),
// or the parent's velocity and no projection.
enum class Resampling { projected, plain };
// A fine particle that has left its zone and finds no group of four to merge with: it waits,
// fine, for partners, or the coarse fluid around it absorbs it (refinement/split_merge.hpp).
enum class StrayRule { wait, absorb };

/// The names of an option's values, in the order of --help.
template <class E>
struct OptionNames;

#define ISPH_OPTION_NAMES(Enum, ...)                                                   \
  template <>                                                                          \
  struct OptionNames<Enum> {                                                           \
    static constexpr std::pair<std::string_view, Enum> list[] = {__VA_ARGS__};         \
  };

ISPH_OPTION_NAMES(BodyShape, {"circle", BodyShape::circle}, {"square", BodyShape::square},
                  {"none", BodyShape::none})
ISPH_OPTION_NAMES(WallLayout, {"on_surface", WallLayout::on_surface}, {"half_spacing", WallLayout::half_spacing})
ISPH_OPTION_NAMES(SchemePreset, {"lee2007", SchemePreset::lee2007}, {"modern", SchemePreset::modern})
ISPH_OPTION_NAMES(KernelType, {"quintic", KernelType::quintic}, {"cubic", KernelType::cubic},
                  {"wendland2", KernelType::wendland2})
ISPH_OPTION_NAMES(ViscousForm, {"monaghan", ViscousForm::monaghan}, {"morris", ViscousForm::morris})
ISPH_OPTION_NAMES(ViscousCorrection, {"graded_only", ViscousCorrection::graded_only}, {"always", ViscousCorrection::always})
ISPH_OPTION_NAMES(WallPressure, {"copy_normal", WallPressure::copy_normal},
                  {"body_force", WallPressure::body_force},
                  {"extrapolated", WallPressure::extrapolated})
ISPH_OPTION_NAMES(DummyPressurePoint, {"nearest_edge", DummyPressurePoint::nearest_edge},
                  {"foot_point", DummyPressurePoint::foot_point})
ISPH_OPTION_NAMES(WallVelocity, {"zero", WallVelocity::zero},
                  {"extrapolated", WallVelocity::extrapolated})
ISPH_OPTION_NAMES(Correction, {"none", Correction::none}, {"renormalised", Correction::renormalised},
                  {"zero_sum", Correction::zero_sum})
ISPH_OPTION_NAMES(LaplacianCorrection, {"none", LaplacianCorrection::none},
                  {"renormalised", LaplacianCorrection::renormalised})
ISPH_OPTION_NAMES(PressureLevel, {"minimum_zero", PressureLevel::minimum_zero},
                  {"reference_zero", PressureLevel::reference_zero})
ISPH_OPTION_NAMES(GradientForm, {"symmetric", GradientForm::symmetric},
                  {"difference", GradientForm::difference})
ISPH_OPTION_NAMES(ShiftingLaw, {"none", ShiftingLaw::none}, {"xu2009", ShiftingLaw::xu2009},
                  {"lind2012", ShiftingLaw::lind2012})
ISPH_OPTION_NAMES(ShiftingGradient, {"plain", ShiftingGradient::plain}, {"corrected", ShiftingGradient::corrected})
ISPH_OPTION_NAMES(PositionUpdate, {"new_velocity", PositionUpdate::new_velocity},
                  {"mean_velocity", PositionUpdate::mean_velocity})
ISPH_OPTION_NAMES(DivergencePositions, {"start", DivergencePositions::start},
                  {"midpoint", DivergencePositions::midpoint}, {"end", DivergencePositions::end})
ISPH_OPTION_NAMES(TimeIntegration, {"euler", TimeIntegration::euler}, {"midpoint", TimeIntegration::midpoint})
ISPH_OPTION_NAMES(InitialVelocity, {"poiseuille", InitialVelocity::poiseuille},
                  {"rest", InitialVelocity::rest}, {"interpolated", InitialVelocity::interpolated})
ISPH_OPTION_NAMES(Interpolation, {"mls", Interpolation::mls}, {"shepard", Interpolation::shepard})
ISPH_OPTION_NAMES(PlateResolution, {"coarse", PlateResolution::coarse}, {"graded", PlateResolution::graded})
ISPH_OPTION_NAMES(Resampling, {"projected", Resampling::projected}, {"plain", Resampling::plain})
ISPH_OPTION_NAMES(StrayRule, {"wait", StrayRule::wait}, {"absorb", StrayRule::absorb})
#undef ISPH_OPTION_NAMES

/// The name of an option value, as the namelist spells it.
template <class E>
std::string option_name(E value) {
  for (const auto& [name, v] : OptionNames<E>::list)
    if (v == value) return std::string(name);
  return "?";
}

/// The value named `name`; false if no value has that name.
template <class E>
bool option_from_name(std::string_view name, E& value) {
  for (const auto& [n, v] : OptionNames<E>::list)
    if (n == name) {
      value = v;
      return true;
    }
  return false;
}

}  // namespace isph
