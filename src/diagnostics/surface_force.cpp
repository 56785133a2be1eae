#include "diagnostics/surface_force.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace isph {

SurfaceForce::SurfaceForce(BodyShape shape, double diameter, int points_per_quarter)
    : shape_(shape), half_(0.5 * diameter) {
  const int n = points_per_quarter;
  if (shape == BodyShape::square) {
    const int normals[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    for (const auto& nn : normals)
      for (int k = 0; k < n; ++k) {
        const double s = ((k + 0.5) / n - 0.5) * diameter;
        const double nx = nn[0], ny = nn[1];
        points_.push_back({half_ * nx + s * std::fabs(ny), half_ * ny + s * std::fabs(nx), nx, ny, diameter / n});
      }
  } else if (shape == BodyShape::circle) {
    for (int k = 0; k < 4 * n; ++k) {
      const double theta = (k + 0.5) / (4 * n) * 2 * M_PI;
      points_.push_back({half_ * std::cos(theta), half_ * std::sin(theta), std::cos(theta), std::sin(theta),
                         M_PI * diameter / (4 * n)});
    }
  }
}

void SurfaceForce::build_polygon(const ParticleStore& s, std::size_t owned, MPI_Comm comm) {
  std::vector<double> mine;  // (id, x, y) of this rank's edge particles of the body
  for (std::size_t a = 0; a < owned; ++a)
    if (s.wall[a] == Wall::body && s.kind[a] == Kind::edge)
      mine.insert(mine.end(), {static_cast<double>(s.id[a]), s.x[a], s.y[a]});
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(ranks), displacements(ranks, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm);
  std::partial_sum(counts.begin(), counts.end() - 1, displacements.begin() + 1);
  std::vector<double> all(displacements.back() + counts.back());
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displacements.data(), MPI_DOUBLE, comm);
  // Round the body (centred at the origin) by angle, anticlockwise: the outward n ds of vertex
  // i is half the chord from vertex i-1 to vertex i+1 turned clockwise.
  const std::size_t n = all.size() / 3;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    return std::atan2(all[3 * i + 2], all[3 * i + 1]) < std::atan2(all[3 * j + 2], all[3 * j + 1]);
  });
  edge_normal_ds_.clear();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t before = order[(k + n - 1) % n], after = order[(k + 1) % n];
    const double chord_x = all[3 * after + 1] - all[3 * before + 1], chord_y = all[3 * after + 2] - all[3 * before + 2];
    edge_normal_ds_[static_cast<std::int64_t>(all[3 * order[k]])] = {0.5 * chord_y, -0.5 * chord_x};
  }
  polygon_built_ = true;
}

namespace {
// The first unknown of the 3 x 3 system M c = r (Gaussian elimination with partial pivoting);
// false if M is singular to round-off.
bool first_unknown(double M[3][3], double r[3], double& c0) {
  const double scale = std::max({std::fabs(M[0][0]), std::fabs(M[1][1]), std::fabs(M[2][2])});
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int row = col + 1; row < 3; ++row)
      if (std::fabs(M[row][col]) > std::fabs(M[pivot][col])) pivot = row;
    if (!(std::fabs(M[pivot][col]) > 1e-12 * scale)) return false;
    std::swap(M[pivot], M[col]);
    std::swap(r[pivot], r[col]);
    for (int row = col + 1; row < 3; ++row) {
      const double f = M[row][col] / M[col][col];
      for (int k = col; k < 3; ++k) M[row][k] -= f * M[col][k];
      r[row] -= f * r[col];
    }
  }
  double c[3];
  for (int row = 2; row >= 0; --row) {
    double sum = r[row];
    for (int k = row + 1; k < 3; ++k) sum -= M[row][k] * c[k];
    c[row] = sum / M[row][row];
  }
  c0 = c[0];
  return true;
}
}  // namespace

bool SurfaceForce::fit_wall_gradient(const Point& q, const ParticleStore& s, const std::vector<std::int32_t>& near,
                                     const std::vector<double>& u, const std::vector<double>& v,
                                     const Kernel& kernel, double h, double& dudn, double& dvdn) const {
  const double radius = kernel.support_over_h() * h;
  const double tx = -q.ny, ty = q.nx;  // tangent
  double M[3][3] = {}, ru[3] = {}, rv[3] = {};
  int used = 0;
  for (const std::int32_t a : near) {
    const double dx = s.x[a] - q.x, dy = s.y[a] - q.y, dist = std::hypot(dx, dy);
    if (dist >= radius) continue;
    double d, along;
    if (shape_ == BodyShape::circle) {
      const double r = std::hypot(s.x[a], s.y[a]);
      d = r - half_;
      along = -half_ * std::atan2(s.x[a] * q.ny - s.y[a] * q.nx, s.x[a] * q.nx + s.y[a] * q.ny);
    } else {
      d = dx * q.nx + dy * q.ny;
      const double on_face = s.x[a] * tx + s.y[a] * ty;
      if (std::fabs(on_face) > half_) continue;  // over another face
      along = dx * tx + dy * ty;
    }
    if (d <= 0) continue;
    const double w = kernel.W(dist, h);
    const double b[3] = {d, d * d, d * along};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) M[i][j] += w * b[i] * b[j];
      ru[i] += w * b[i] * u[a];
      rv[i] += w * b[i] * v[a];
    }
    ++used;
  }
  if (used < 3) return false;
  double Mv[3][3];
  std::copy(&M[0][0], &M[0][0] + 9, &Mv[0][0]);
  return first_unknown(M, ru, dudn) && first_unknown(Mv, rv, dvdn);
}

WallForce SurfaceForce::measure(const ParticleStore& s, std::size_t owned, const std::vector<double>& u,
                                const std::vector<double>& v, double viscosity, const Kernel& kernel, double h,
                                double x_first, double x_last, MPI_Comm comm) {
  if (!polygon_built_) build_polygon(s, owned, comm);
  WallForce f;
  for (std::size_t a = 0; a < owned; ++a) {
    if (s.wall[a] != Wall::body || s.kind[a] != Kind::edge) continue;
    const auto it = edge_normal_ds_.find(s.id[a]);
    if (it == edge_normal_ds_.end()) continue;
    f.pressure_x -= s.p[a] * it->second.first;
    f.pressure_y -= s.p[a] * it->second.second;
  }
  // The fluid (owned and ghosts) within one support of the body's bounding square.
  const double reach = half_ + kernel.support_over_h() * h;
  std::vector<std::int32_t> near;
  for (std::size_t a = 0; a < s.size(); ++a)
    if (s.kind[a] == Kind::fluid && std::fabs(s.x[a]) < reach && std::fabs(s.y[a]) < reach)
      near.push_back(static_cast<std::int32_t>(a));
  for (const Point& q : points_) {
    if (q.x < x_first || q.x >= x_last) continue;
    double dudn = 0, dvdn = 0;
    if (!fit_wall_gradient(q, s, near, u, v, kernel, h, dudn, dvdn)) {
      f.viscous_x = f.viscous_y = NAN;  // visible in the output, never a silent gap
      return f;
    }
    f.viscous_x += viscosity * dudn * q.ds;
    f.viscous_y += viscosity * dvdn * q.ds;
  }
  return f;
}

}  // namespace isph
