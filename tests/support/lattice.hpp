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

/// A doubly periodic unit-square lattice of n x n fluid particles with its neighbour list.
struct PeriodicLattice {
  ParticleStore particles;
  DomainBox box;
  NeighbourList list;
  double dr, h;

  PeriodicLattice(int n, double h_over_dr, KernelType kernel = KernelType::quintic) {
    dr = 1.0 / n;
    h = h_over_dr * dr;
    box.x_min = 0;
    box.length_x = 1;
    box.y_min = 0;
    box.length_y = 1;
    box.periodic_y = true;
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
      fill_kernel_gradients(k, particles.h, list);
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

}  // namespace isph::test
