// SPH interpolation of the fluid particles' velocity and pressure at arbitrary points, with the
// kernel weights W(|x - x_b|, h_b) V_b (each particle's own h and volume), either Shepard-normalised (exact for constants) or with
// the linear moving-least-squares correction of those weights (exact for linear fields; it
// falls back to Shepard where the fluid neighbourhood is too one-sided to fit a plane).
// Used by the time-averaged grid fields (diagnostics/field_sampler) and by the start from a
// coarser run's state (time/initial_field).
#pragma once
#include <vector>

#include "input/options.hpp"
#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

namespace isph {

/// Interpolated u, v, p at each point; `valid` is 0 where the fluid fills less than a quarter
/// of the kernel support around the point (inside the body and the walls), and the values
/// there are NaN.
struct PointValues {
  std::vector<double> u, v, p;
  std::vector<char> valid;
};

/// Interpolates the fluid particles of `source` (in `box`, with their h and volume fields) at
/// the points (X[k], Y[k]) with the kernel `kernel`.
PointValues interpolate_fluid(const ParticleStore& source, const DomainBox& box, KernelType kernel,
                              Interpolation how, const std::vector<double>& X,
                              const std::vector<double>& Y);

}  // namespace isph
