// Time-averaged fields on a regular grid, accumulated while the solver runs (no snapshots
// needed): the averaged velocity vectors and axial velocity of the paper's Figs. 3-5, 8 and 9,
// and the centreline velocity u(x, 0) that gives the recirculation length (postproc/).
// Fluid-particle velocity and pressure are interpolated to the grid nodes (sph/interpolation:
// Shepard or linear moving least squares). Samples are
// summed in blocks of a tenth of the averaging window so that the mean can cover the last
// `average_window` time units of a run whose end (the steady stop) is not known in advance.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "input/parameters.hpp"
#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"
#include "sph/interpolation.hpp"

namespace isph {

/// Grid nodes at whole multiples of the spacing; values are stored row by row (y outer).
struct SamplingGrid {
  std::vector<double> x, y;
  std::size_t nodes() const { return x.size() * y.size(); }
};

/// Nodes k * spacing inside [x_lo, x_hi] x [y_lo, y_hi].
SamplingGrid make_sampling_grid(double spacing, double x_lo, double x_hi, double y_lo, double y_hi);

/// One block of samples: per-node sums and the number of samples valid at each node.
struct SampleBlock {
  double t_first = 0, t_last = 0;
  std::int64_t samples = 0;
  std::vector<double> u, v, p;
  std::vector<std::int32_t> count;
};

/// The averaged fields (NaN at nodes no sample reached: inside the body and the walls).
struct AveragedFields {
  std::vector<double> u, v, p;
  std::vector<std::int32_t> count;
  std::int64_t samples = 0;
  double t_first = 0, t_last = 0;
};

class FieldSampler {
public:
  /// `kernel` as the scheme's; each particle interpolates with its own h and volume.
  FieldSampler(const SamplingParams& params, const DomainBox& box, SamplingGrid grid,
               KernelType kernel);

  bool enabled() const { return interval_ > 0; }
  /// Whether a sample is due at time t (t_start + k interval reached since the last one).
  bool due(double t) const;
  /// Interpolates the fluid particles to the grid and adds the result to the current block.
  void sample(const ParticleStore& particles, double t);
  /// Instantaneous interpolated fields (no averaging); for tests and single frames.
  AveragedFields interpolate(const ParticleStore& particles) const;
  /// Mean over the blocks inside the averaging window that ends at the last sample.
  AveragedFields average() const;

  const SamplingGrid& grid() const { return grid_; }
  const std::vector<SampleBlock>& blocks() const { return blocks_; }
  void restore(std::vector<SampleBlock> blocks);

private:
  SampleBlock& current_block(double t);

  double interval_, t_start_, window_;
  Interpolation interpolation_;
  DomainBox box_;
  SamplingGrid grid_;
  KernelType kernel_;
  std::vector<SampleBlock> blocks_;
};

}  // namespace isph
