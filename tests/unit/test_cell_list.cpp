// Neighbour search against brute force, periodic wrap included, and the cell sort.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>
#include <set>

#include "particles/cell_list.hpp"
#include "particles/particle_store.hpp"

using namespace isph;

namespace {

// Mixed sizes: h = radius for x < 0, radius / 2 for 0 <= x < 2, radius / 4 beyond, and every
// 50th particle of the finest zone at radius (a stray coarse particle among fine ones); pairs
// closer than (h_a + h_b) / 2, cells one smallest h wide.
void compare_with_brute_force(bool periodic_y, bool mixed_sizes = false) {
  DomainBox box{-3.0, 7.0, -1.0, 2.5, periodic_y};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(box.x_min, box.x_min + box.length_x);
  std::uniform_real_distribution<double> uy(box.y_min, box.y_min + box.length_y);
  std::vector<double> x, y;
  for (int i = 0; i < 1500; ++i) {
    x.push_back(ux(rng));
    y.push_back(uy(rng));
  }
  // Particles on and next to the periodic seams and cell faces.
  for (double s : {-3.0, -2.9999999, 3.9999999, 0.0}) {
    x.push_back(s);
    y.push_back(0.3);
  }
  const double radius = 0.37;
  std::vector<double> h(x.size(), radius);
  if (mixed_sizes)
    for (std::size_t i = 0; i < x.size(); ++i)
      h[i] = x[i] < 0 ? radius : x[i] < 2 ? radius / 2 : i % 50 == 0 ? radius : radius / 4;
  CellList cells(box, mixed_sizes ? radius / 4 : radius);
  cells.bin(x, y);
  NeighbourList list;
  build_neighbour_list(cells, box, x, y, h, 1.0, list);
  std::size_t wrapped = 0;
  for (std::size_t a = 0; a < x.size(); ++a) {
    std::set<int> expected, found;
    for (std::size_t b = 0; b < x.size(); ++b) {
      if (a == b) continue;
      const double dx = box.wrap_dx(x[a] - x[b]), dy = box.wrap_dy(y[a] - y[b]);
      const double reach = (h[a] + h[b]) / 2;
      if (dx * dx + dy * dy < reach * reach) {
        expected.insert(static_cast<int>(b));
        wrapped += std::fabs(x[a] - x[b]) > 0.5 * box.length_x;
      }
    }
    for (auto k = list.offset[a]; k < list.offset[a + 1]; ++k) {
      found.insert(list.index[k]);
      const int b = list.index[k];
      EXPECT_DOUBLE_EQ(list.dx[k], box.wrap_dx(x[a] - x[b]));
      EXPECT_DOUBLE_EQ(list.dy[k], box.wrap_dy(y[a] - y[b]));
    }
    ASSERT_EQ(found, expected) << "particle " << a;
    ASSERT_EQ(list.offset[a + 1] - list.offset[a], static_cast<std::int64_t>(expected.size()));
  }
  EXPECT_GT(wrapped, 10u);  // the test really exercised pairs across the seam
}

}  // namespace

TEST(CellList, MatchesBruteForcePeriodicX) { compare_with_brute_force(false); }
TEST(CellList, MatchesBruteForceDoublyPeriodic) { compare_with_brute_force(true); }
TEST(CellList, MatchesBruteForceWithParticlesOfThreeSizes) {
  compare_with_brute_force(false, true);
  compare_with_brute_force(true, true);
}

TEST(CellList, SameListForAnyThreadCountAndForAPrefixOfRows) {
  // The build splits the rows over OpenMP threads (the first writes in place, the others are
  // copied in behind): 1, 2 and 3 threads, and a rebuild into a used list, give the same list;
  // listing the first rows only gives those rows of the full list.
  DomainBox box{0.0, 5.0, 0.0, 3.0, false};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(0.0, 5.0), uy(0.0, 3.0);
  std::vector<double> x, y;
  for (int i = 0; i < 2000; ++i) {
    x.push_back(ux(rng));
    y.push_back(uy(rng));
  }
  const double radius = 0.3;
  CellList cells(box, radius);
  cells.bin(x, y);
  const int threads_before = omp_get_max_threads();
  omp_set_num_threads(1);
  NeighbourList reference;
  build_neighbour_list(cells, box, x, y, std::vector<double>(x.size(), radius), 1.0, reference);
  ASSERT_GT(reference.index.size(), 20000u);
  for (int threads : {2, 3, 1}) {
    omp_set_num_threads(threads);
    NeighbourList list;
    build_neighbour_list(cells, box, x, y, std::vector<double>(x.size(), radius), 1.0, list);
    build_neighbour_list(cells, box, x, y, std::vector<double>(x.size(), radius), 1.0, list);  // into a list of the right size
    EXPECT_EQ(list.offset, reference.offset) << threads << " threads";
    EXPECT_EQ(list.index, reference.index) << threads << " threads";
    EXPECT_EQ(list.dx, reference.dx) << threads << " threads";
    EXPECT_EQ(list.r2, reference.r2) << threads << " threads";
    EXPECT_EQ(list.F.size(), list.index.size());
    NeighbourList prefix;
    build_neighbour_list(cells, box, x, y, std::vector<double>(x.size(), radius), 1.0, prefix, 777);
    ASSERT_EQ(prefix.rows(), 777u);
    EXPECT_TRUE(std::equal(prefix.index.begin(), prefix.index.end(), reference.index.begin()));
    EXPECT_EQ(static_cast<std::int64_t>(prefix.index.size()), reference.offset[777]);
  }
  omp_set_num_threads(threads_before);
}

TEST(CellList, SortedOrderGroupsParticlesByCell) {
  DomainBox box{0.0, 4.0, 0.0, 4.0, false};
  ParticleStore s;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 4.0);
  for (int i = 0; i < 400; ++i) s.push_back(u(rng), u(rng), Kind::fluid, Wall::none, -1, 0, 0);
  // A dummy owned by an edge particle must keep its owner through the reorder.
  s.push_back(2.0, 0.0, Kind::edge, Wall::bottom_plate, -1, 0, 1);
  s.push_back(2.0, -0.1, Kind::dummy, Wall::bottom_plate, 400, 0, 1);
  s.refresh_owner_indices();
  CellList cells(box, 0.5);
  cells.bin(s.x, s.y);
  s.reorder(cells.sorted_order());
  int previous = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int c = cells.cell_of(s.x[i], s.y[i]);
    EXPECT_GE(c, previous);
    previous = c;
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.kind[i] != Kind::dummy) continue;
    EXPECT_EQ(s.id[s.owner[i]], 400);
    EXPECT_EQ(s.kind[s.owner[i]], Kind::edge);
  }
}

TEST(DomainBox, WrapsPositionsIntoTheBox) {
  DomainBox box{-3.0, 31.0, -3.0, 6.0, false};
  EXPECT_NEAR(box.wrap_x(28.5), -2.5, 1e-12);
  EXPECT_NEAR(box.wrap_x(-3.5), 27.5, 1e-12);
  EXPECT_NEAR(box.wrap_dx(30.0), -1.0, 1e-12);
  EXPECT_DOUBLE_EQ(box.wrap_y(100.0), 100.0);
}
