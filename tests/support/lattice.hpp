// Test fixtures: regular lattices of particles and their neighbour lists.
#pragma once
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"
#include "sph/kernels.hpp"

namespace isph::test {

/// The doubly periodic unit square [0, 1) x [0, 1).
inline DomainBox unit_periodic_square() {
  DomainBox box;
  box.x_min = 0;
  box.length_x = 1;
  box.y_min = 0;
  box.length_y = 1;
  box.periodic_y = true;
  return box;
}

/// A doubly periodic unit-square lattice of n x n fluid particles with its neighbour list.
struct PeriodicLattice {
  ParticleStore particles;
  DomainBox box;
  NeighbourList list;
  double dr, h;

  PeriodicLattice(int n, double h_over_dr, KernelType kernel = KernelType::quintic) : box(unit_periodic_square()) {
    dr = 1.0 / n;
    h = h_over_dr * dr;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        particles.push_back((i + 0.5) * dr, (j + 0.5) * dr, Kind::fluid, Wall::none, -1, 0, 0);
    std::fill(particles.h.begin(), particles.h.end(), h);
    std::fill(particles.volume.begin(), particles.volume.end(), dr * dr);
    std::fill(particles.mass.begin(), particles.mass.end(), dr * dr);  // rho = 1
    particles.refresh_owner_indices();
    rebuild_neighbours(kernel);
  }
  /// After the particles were moved or re-ordered.
  void rebuild_neighbours(KernelType kernel = KernelType::quintic) {
    Kernel(kernel).visit(h, [&](auto k) {
      CellList cells(box, k.radius());
      cells.bin(particles.x, particles.y);
      build_neighbour_list(cells, box, particles.x, particles.y, particles.h,
                           Kernel(kernel).support_over_h(), list);
      fill_kernel_gradients(k, particles.h, list, true);  // W too, for the 'zero_sum' tests
    });
  }
  /// Moves every particle by up to `fraction` dr in x and y (uniform, seeded), wrapped into
  /// the box, and rebuilds the neighbour list: the disorder of a wake.
  void jitter(double fraction, unsigned seed, KernelType kernel = KernelType::quintic) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> d(-fraction * dr, fraction * dr);
    for (std::size_t a = 0; a < size(); ++a) {
      particles.x[a] = box.wrap_x(particles.x[a] + d(rng));
      particles.y[a] = box.wrap_y(particles.y[a] + d(rng));
    }
    rebuild_neighbours(kernel);
  }
  std::size_t size() const { return particles.size(); }
};


/// The periodic unit square of PeriodicLattice with the strip fine_x_min <= x < fine_x_max one
/// level finer: each coarse particle there replaced by four daughters at +-dr/4 with a quarter
/// of its mass and volume and half its h (the split of refinement/split_merge.hpp), so the set
/// has two zone faces, x = fine_x_min and x = fine_x_max. `jitter` moves every particle by up
/// to that fraction of its own spacing (seeded).
struct GradedPeriodicLattice {
  ParticleStore particles;
  DomainBox box;
  NeighbourList list;
  double dr, h;  // of the coarse level

  GradedPeriodicLattice(int n, double h_over_dr, double fine_x_min, double fine_x_max,
                        double jitter = 0, unsigned seed = 1)
      : box(unit_periodic_square()) {
    dr = 1.0 / n;
    h = h_over_dr * dr;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> d(-jitter, jitter);
    auto add = [&](double x, double y, double spacing, int level) {
      const std::size_t a = particles.size();
      particles.push_back(box.wrap_x(x + d(rng) * spacing), box.wrap_y(y + d(rng) * spacing), Kind::fluid,
                          Wall::none, -1, 0, 0);
      particles.h[a] = h_over_dr * spacing;
      particles.volume[a] = spacing * spacing;
      particles.mass[a] = spacing * spacing;  // rho = 1
      particles.level[a] = static_cast<std::int8_t>(level);
    };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = (i + 0.5) * dr, y = (j + 0.5) * dr;
        if (x < fine_x_min || x >= fine_x_max) {
          add(x, y, dr, 0);
          continue;
        }
        for (int q = 0; q < 4; ++q) add(x + (q % 2 ? 0.25 : -0.25) * dr, y + (q / 2 ? 0.25 : -0.25) * dr, dr / 2, 1);
      }
    particles.refresh_owner_indices();
    rebuild_neighbours();
  }
  void rebuild_neighbours(KernelType kernel = KernelType::quintic) {
    const Kernel k(kernel);
    CellList cells(box, k.support_over_h() * h / 2);  // one smallest support wide
    cells.bin(particles.x, particles.y);
    build_neighbour_list(cells, box, particles.x, particles.y, particles.h, k.support_over_h(), list);
    k.visit(h, [&](auto kk) { fill_kernel_gradients(kk, particles.h, list, true); });  // W: 'zero_sum'
  }
  bool fine(std::size_t a) const { return particles.level[a] == 1; }
  std::size_t size() const { return particles.size(); }
};

}  // namespace isph::test
