#include "diagnostics/field_sampler.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "sph/kernels.hpp"

namespace isph {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// A node is sampled only where the fluid fills at least this share of its kernel support
// (about half at a plate, nothing inside the body or the walls).
constexpr double min_fluid_share = 0.25;

std::vector<double> multiples(double spacing, double lo, double hi) {
  std::vector<double> v;
  const auto first = static_cast<long>(std::ceil(lo / spacing - 1e-9));
  const auto last = static_cast<long>(std::floor(hi / spacing + 1e-9));
  for (long k = first; k <= last; ++k) v.push_back(static_cast<double>(k) * spacing);
  return v;
}

struct NodeValue {
  double u = nan, v = nan, p = nan;
  bool valid = false;
};

// Kernel-weighted fit of f ~ a0 + a1 dx + a2 dy around the node (dx in units of h); with
// `shepard` only a0 (the normalised weighted mean). Returns a0 for u, v, p.
template <class K>
NodeValue interpolate_node(const ScaledKernel<K>& kernel, Interpolation how, const CellList& cells,
                           const DomainBox& box, const ParticleStore& s, double X, double Y,
                           double volume) {
  const double radius2 = kernel.radius() * kernel.radius(), inv_h = 1.0 / kernel.h;
  double M[3][3] = {}, fu[3] = {}, fv[3] = {}, fp[3] = {};
  int around[9];
  const int m = cells.neighbour_cells(cells.cell_of(X, Y), around);
  const auto& start = cells.cell_start();
  const auto& members = cells.cell_particles();
  for (int c = 0; c < m; ++c)
    for (int j = start[around[c]]; j < start[around[c] + 1]; ++j) {
      const std::int32_t b = members[j];
      if (s.kind[b] != Kind::fluid) continue;
      const double dx = box.wrap_dx(s.x[b] - X), dy = box.wrap_dy(s.y[b] - Y);
      const double r2 = dx * dx + dy * dy;
      if (r2 >= radius2) continue;
      const double w = kernel.W(std::sqrt(r2)) * volume;
      const double basis[3] = {1.0, dx * inv_h, dy * inv_h};
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) M[i][k] += w * basis[i] * basis[k];
        fu[i] += w * basis[i] * s.u[b];
        fv[i] += w * basis[i] * s.v[b];
        fp[i] += w * basis[i] * s.p[b];
      }
    }
  NodeValue out;
  const double share = M[0][0];
  if (share < min_fluid_share) return out;
  out.valid = true;
  out.u = fu[0] / share;
  out.v = fv[0] / share;
  out.p = fp[0] / share;
  if (how == Interpolation::shepard) return out;
  // Cramer's rule for a0 of M a = f. The determinant over share^3 measures how well the
  // neighbourhood spans a plane; next to a wall a one-sided fit is kept only if well posed.
  auto det3 = [](const double A[3][3]) {
    return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
           A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  };
  const double det = det3(M);
  if (!(det > 1e-4 * share * share * share)) return out;
  auto first_unknown = [&](const double f[3]) {
    double A[3][3];
    for (int i = 0; i < 3; ++i) {
      A[i][0] = f[i];
      A[i][1] = M[i][1];
      A[i][2] = M[i][2];
    }
    return det3(A) / det;
  };
  out.u = first_unknown(fu);
  out.v = first_unknown(fv);
  out.p = first_unknown(fp);
  return out;
}
}  // namespace

SamplingGrid make_sampling_grid(double spacing, double x_lo, double x_hi, double y_lo, double y_hi) {
  if (!(spacing > 0)) throw std::invalid_argument("sampling grid spacing must be positive");
  return {multiples(spacing, x_lo, x_hi), multiples(spacing, y_lo, y_hi)};
}

Interpolation interpolation_from_name(const std::string& name) {
  if (name == "mls") return Interpolation::mls;
  if (name == "shepard") return Interpolation::shepard;
  throw std::invalid_argument("unknown interpolation '" + name + "'");
}

FieldSampler::FieldSampler(const SamplingParams& params, const DomainBox& box, SamplingGrid grid,
                           const std::string& kernel, double h, double volume)
    : interval_(params.interval),
      t_start_(params.t_start),
      window_(params.average_window),
      interpolation_(interpolation_from_name(params.interpolation)),
      box_(box),
      grid_(std::move(grid)),
      kernel_(kernel),
      h_(h),
      volume_(volume) {}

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
  with_kernel(kernel_, h_, [&](auto kernel) {
    CellList cells(box_, kernel.radius());
    cells.bin(s.x, s.y);
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < nodes; ++k) {
      const NodeValue value = interpolate_node(kernel, interpolation_, cells, box_, s,
                                               grid_.x[k % nx], grid_.y[k / nx], volume_);
      if (!value.valid) continue;
      f.u[k] = value.u;
      f.v[k] = value.v;
      f.p[k] = value.p;
      f.count[k] = 1;
    }
  });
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
