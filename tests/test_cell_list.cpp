// The reference cell list against a brute-force O(N^2) oracle: pair lists compare exactly.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>

#include "physics/cell_index.hpp"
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

TEST(CellIndex, IsTheFloorOfTheQuotientAndClampsWhatNoInt64Holds) {
  EXPECT_EQ(cell_index(2.5e-6, 1e-6), 2);
  EXPECT_EQ(cell_index(-0.5e-6, 1e-6), -1);  // floor, not truncation toward zero
  EXPECT_EQ(cell_index(0.0, 1e-6), 0);
  // A runaway particle: 1e300 / 1e-6 has no std::int64_t (converting it is undefined behaviour); the
  // index stops at 2^52, which leaves room for the +-1 neighbour offsets and the group strides.
  constexpr std::int64_t farthest = std::int64_t{1} << 52;
  EXPECT_EQ(cell_index(1e300, 1e-6), farthest);
  EXPECT_EQ(cell_index(-1e300, 1e-6), -farthest);
  EXPECT_EQ(cell_index(std::numeric_limits<double>::infinity(), 1e-6), farthest);
  EXPECT_EQ(cell_index(std::numeric_limits<double>::quiet_NaN(), 1e-6), -farthest);
}

}  // namespace
}  // namespace dustagg
