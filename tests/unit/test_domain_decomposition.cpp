// Slab cuts by cost (parallel/domain_decomposition.hpp): equal shares of a cost histogram, the
// tied range of foot-point dummies kept whole, slabs too narrow refused.
#include <gtest/gtest.h>

#include <vector>

#include "parallel/domain_decomposition.hpp"

using namespace isph;

namespace {
// The cost of [0, x) under a histogram of bins `width` wide, linear within a bin.
double cost_below(const std::vector<double>& cost, double width, double x) {
  double c = 0;
  for (std::size_t k = 0; k < cost.size(); ++k) {
    const double lo = k * width, hi = lo + width;
    if (x >= hi) c += cost[k];
    else if (x > lo) c += cost[k] * (x - lo) / width;
  }
  return c;
}
}  // namespace

TEST(DomainDecomposition, CostBalancedCutsGiveEqualSharesAroundTiedEdges) {
  // A channel 100 long in 1000 bins: cost 1 per bin, 16 per bin over 20 <= x < 30 (a zone two
  // levels finer): the slabs crowd around the zone.
  const double length = 100, width = 0.1;
  std::vector<double> cost(1000, 1.0);
  for (int k = 200; k < 300; ++k) cost[k] = 16;
  const double total = cost_below(cost, width, length);
  for (int ranks : {2, 3, 4}) {
    const std::vector<double> cuts = cost_balanced_cuts(cost, length, ranks, length, -1, 1.0);
    ASSERT_EQ(cuts.size(), static_cast<std::size_t>(ranks + 1));
    EXPECT_EQ(cuts.front(), 0.0);
    EXPECT_EQ(cuts.back(), length);
    for (int r = 0; r < ranks; ++r)
      EXPECT_NEAR(cost_below(cost, width, cuts[r + 1]) - cost_below(cost, width, cuts[r]), total / ranks, 1e-9 * total)
          << ranks << " ranks, slab " << r;
  }
  // Two ranks: total 900 + 1600 = 2500, half below 200 + 160 (x - 20) = 1250, x = 26.5625.
  const std::vector<double> two = cost_balanced_cuts(cost, length, 2, length, -1, 1.0);
  EXPECT_NEAR(two[1], 26.5625, 1e-9);
  // A cut inside the tied range (x in (24, 28]) moves just past its end.
  const std::vector<double> tied = cost_balanced_cuts(cost, length, 2, 24.0, 28.0, 1.0);
  EXPECT_GT(tied[1], 28.0);
  EXPECT_LT(tied[1], 28.0 + 1e-6);
  // Four ranks: cuts at 22.65625, 26.5625, 37.5 (the second slab 3.90625 wide): refused (empty)
  // when the slabs must be 4 wide, accepted at 3.8.
  const std::vector<double> four = cost_balanced_cuts(cost, length, 4, length, -1, 3.8);
  ASSERT_EQ(four.size(), 5u);
  EXPECT_NEAR(four[1], 22.65625, 1e-9);
  EXPECT_NEAR(four[3], 37.5, 1e-9);
  EXPECT_TRUE(cost_balanced_cuts(cost, length, 4, length, -1, 4.0).empty());
}
