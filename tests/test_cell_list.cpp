// The reference cell list against a brute-force O(N^2) oracle: pair lists compare exactly.
#include <gtest/gtest.h>

#include <random>

#include "reference/cell_list.hpp"

namespace dustagg {
namespace {

std::vector<std::pair<int, int>> brute_force(const std::vector<Vec3>& x, double distance) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < static_cast<int>(x.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(x.size()); ++j)
      if ((x[i] - x[j]).squaredNorm() < distance * distance) pairs.emplace_back(i, j);
  return pairs;
}

TEST(CellList, MatchesBruteForceOnRandomClouds) {
  std::mt19937_64 rng(3);
  for (double box : {2.0, 5.0, 20.0}) {
    std::uniform_real_distribution<double> u(-box, box);
    std::vector<Vec3> x(800);
    for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
    const auto pairs = reference::pairs_within(x, 1.0);
    EXPECT_EQ(pairs, brute_force(x, 1.0)) << "box " << box;
    EXPECT_FALSE(pairs.empty());
  }
}

TEST(CellList, CopesWithAParticleFarOutside) {
  std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(1e12, -1e12, 3e11), Vec3(1e12 + 0.5, -1e12, 3e11)};
  EXPECT_EQ(reference::pairs_within(x, 1.0), (std::vector<std::pair<int, int>>{{0, 1}, {2, 3}}));
}

}  // namespace
}  // namespace dustagg
