#include "diagnostics/field_sampler.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace isph {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::vector<double> multiples(double spacing, double lo, double hi) {
  std::vector<double> v;
  const auto first = static_cast<long>(std::ceil(lo / spacing - 1e-9));
  const auto last = static_cast<long>(std::floor(hi / spacing + 1e-9));
  for (long k = first; k <= last; ++k) v.push_back(static_cast<double>(k) * spacing);
  return v;
}
}  // namespace

SamplingGrid make_sampling_grid(double spacing, double x_lo, double x_hi, double y_lo, double y_hi) {
  if (!(spacing > 0)) throw std::invalid_argument("sampling grid spacing must be positive");
  return {multiples(spacing, x_lo, x_hi), multiples(spacing, y_lo, y_hi)};
}

FieldSampler::FieldSampler(const SamplingParams& params, const DomainBox& box, SamplingGrid grid,
                           KernelType kernel)
    : interval_(params.interval),
      t_start_(params.t_start),
      window_(params.average_window),
      interpolation_(params.interpolation),
      box_(box),
      grid_(std::move(grid)),
      kernel_(kernel) {}

bool FieldSampler::due(double t) const {
  if (!enabled() || t < t_start_ - 1e-9 * interval_) return false;
  if (blocks_.empty()) return true;
  return t >= blocks_.back().t_last + interval_ * (1 - 1e-9);
}

AveragedFields FieldSampler::interpolate(const ParticleStore& s) const {
  const std::size_t nx = grid_.x.size(), nodes = grid_.nodes();
  AveragedFields f;
  f.u.assign(nodes, nan);
  f.v.assign(nodes, nan);
  f.p.assign(nodes, nan);
  f.count.assign(nodes, 0);
  f.samples = 1;
  std::vector<double> X(nodes), Y(nodes);
  for (std::size_t k = 0; k < nodes; ++k) {
    X[k] = grid_.x[k % nx];
    Y[k] = grid_.y[k / nx];
  }
  const PointValues values = interpolate_fluid(s, box_, kernel_, interpolation_, X, Y);
  for (std::size_t k = 0; k < nodes; ++k) {
    if (!values.valid[k]) continue;
    f.u[k] = values.u[k];
    f.v[k] = values.v[k];
    f.p[k] = values.p[k];
    f.count[k] = 1;
  }
  return f;
}

SampleBlock& FieldSampler::current_block(double t) {
  const double block_length = window_ > 0 ? 0.1 * window_ : std::numeric_limits<double>::infinity();
  if (blocks_.empty() || t >= blocks_.back().t_first + block_length * (1 - 1e-9)) {
    SampleBlock block;
    block.t_first = t;
    block.u.assign(grid_.nodes(), 0.0);
    block.v.assign(grid_.nodes(), 0.0);
    block.p.assign(grid_.nodes(), 0.0);
    block.count.assign(grid_.nodes(), 0);
    blocks_.push_back(std::move(block));
    // Blocks that ended before the window can be dropped.
    while (window_ > 0 && blocks_.size() > 1 && blocks_.front().t_last < t - 1.1 * window_)
      blocks_.erase(blocks_.begin());
  }
  return blocks_.back();
}

void FieldSampler::sample(const ParticleStore& s, double t) {
  const AveragedFields now = interpolate(s);
  SampleBlock& block = current_block(t);
  for (std::size_t k = 0; k < grid_.nodes(); ++k) {
    if (!now.count[k]) continue;
    block.u[k] += now.u[k];
    block.v[k] += now.v[k];
    block.p[k] += now.p[k];
    ++block.count[k];
  }
  block.t_last = t;
  ++block.samples;
}

AveragedFields FieldSampler::average() const {
  AveragedFields f;
  const std::size_t nodes = grid_.nodes();
  f.u.assign(nodes, 0.0);
  f.v.assign(nodes, 0.0);
  f.p.assign(nodes, 0.0);
  f.count.assign(nodes, 0);
  const double end = blocks_.empty() ? 0 : blocks_.back().t_last;
  bool first = true;
  for (const SampleBlock& b : blocks_) {
    // A block counts if it starts inside the window (to within the block length).
    if (window_ > 0 && b.t_first < end - window_ * (1 + 1e-9)) continue;
    if (first) f.t_first = b.t_first;
    first = false;
    f.t_last = b.t_last;
    f.samples += b.samples;
    for (std::size_t k = 0; k < nodes; ++k) {
      f.u[k] += b.u[k];
      f.v[k] += b.v[k];
      f.p[k] += b.p[k];
      f.count[k] += b.count[k];
    }
  }
  for (std::size_t k = 0; k < nodes; ++k) {
    if (f.count[k] == 0) {
      f.u[k] = f.v[k] = f.p[k] = nan;
      continue;
    }
    f.u[k] /= f.count[k];
    f.v[k] /= f.count[k];
    f.p[k] /= f.count[k];
  }
  return f;
}

void FieldSampler::restore(std::vector<SampleBlock> blocks) {
  for (const SampleBlock& b : blocks)
    if (b.u.size() != grid_.nodes() || b.v.size() != grid_.nodes() || b.p.size() != grid_.nodes() ||
        b.count.size() != grid_.nodes())
      throw std::runtime_error("restart: the averaged-field blocks do not match the sampling grid");
  blocks_ = std::move(blocks);
}

}  // namespace isph
