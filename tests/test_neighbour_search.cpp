// The Kokkos engine's cell grid and candidate search (kernels/neighbour_search.hpp), on this build's
// default execution space (the device in a GPU build), against a brute-force O(N^2) oracle: the pair sets
// compare exactly, for several densities, for ensemble groups that overlap in space and never pair, and
// with a particle far outside the others (clamped cells) and one at NaN (never a candidate).
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "neighbour_search.hpp"

namespace dustagg {
namespace {

using Space = Kokkos::DefaultExecutionSpace;
using Pairs = std::set<std::pair<int, int>>;

// The pairs (i < j) of the same group closer than `reach`, by the definition.
Pairs brute_force(const std::vector<Vec3>& x, const std::vector<int>& group, double reach) {
  Pairs pairs;
  for (int i = 0; i < static_cast<int>(x.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(x.size()); ++j)
      if (group[i] == group[j] && (x[i] - x[j]).squaredNorm() < reach * reach) pairs.emplace(i, j);
  return pairs;
}

// The search's candidates as original-id pairs, each list checked to be sorted by id as the contact
// update relies on. The particles are stored in reverse order, so stored and original indices differ.
Pairs searched(const std::vector<Vec3>& x, const std::vector<int>& group, double reach) {
  const int n = static_cast<int>(x.size());
  kernels::ParticleViews<Space> p;
  p.x = kernels::ViewOf<Space, double* [3]>("x", n);
  p.id = kernels::ViewOf<Space, int*>("id", n);
  p.group = kernels::ViewOf<Space, int*>("group", n);
  auto hx = Kokkos::create_mirror_view(p.x);
  auto hid = Kokkos::create_mirror_view(p.id);
  auto hgroup = Kokkos::create_mirror_view(p.group);
  for (int k = 0; k < n; ++k) {
    const int original = n - 1 - k;
    for (int d = 0; d < 3; ++d) hx(k, d) = x[original][d];
    hid(k) = original, hgroup(k) = group[original];
  }
  Kokkos::deep_copy(p.x, hx), Kokkos::deep_copy(p.id, hid), Kokkos::deep_copy(p.group, hgroup);
  kernels::NeighbourSearch<Space> search;
  search.search(n, p, reach, 0);
  auto candidates = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.candidates);
  auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.candidate_count);
  Pairs pairs;
  for (int k = 0; k < n; ++k) {
    for (int u = 0; u < count(k); ++u) {
      pairs.emplace(hid(k), hid(candidates(k, u)));
      if (u > 0) {
        EXPECT_LT(hid(candidates(k, u - 1)), hid(candidates(k, u))) << "candidates of " << hid(k) << " out of order";
      }
    }
  }
  return pairs;
}

TEST(NeighbourSearch, MatchesBruteForceOnRandomClouds) {
  std::mt19937_64 rng(7);
  for (double box : {3.0, 6.0, 30.0}) {  // about 8, 1 and 0.01 neighbours within reach per particle
    std::uniform_real_distribution<double> u(-box, box);
    std::vector<Vec3> x(500);
    for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
    const std::vector<int> one_group(x.size(), 0);
    const Pairs expected = brute_force(x, one_group, 1.0);
    EXPECT_EQ(searched(x, one_group, 1.0), expected) << "box " << box;
    if (box < 10.0) {
      EXPECT_FALSE(expected.empty());
    }
  }
}

TEST(NeighbourSearch, EnsembleGroupsNeverPairEvenWhereTheyOverlap) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  std::vector<Vec3> x(600);
  std::vector<int> group(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = Vec3(u(rng), u(rng), u(rng)), group[k] = static_cast<int>(k % 3);
  const Pairs expected = brute_force(x, group, 1.0);
  EXPECT_EQ(searched(x, group, 1.0), expected);
  EXPECT_LT(expected.size(), brute_force(x, std::vector<int>(x.size(), 0), 1.0).size());  // overlap is real
}

TEST(NeighbourSearch, CopesWithAFarParticleAndANaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(1e12, -1e12, 3e11), Vec3(1e12 + 0.5, -1e12, 3e11),
                            Vec3(nan, 0, 0), Vec3(0.2, 0.1, 0)};
  const std::vector<int> group(x.size(), 0);
  EXPECT_EQ(searched(x, group, 1.0), (Pairs{{0, 1}, {0, 5}, {1, 5}, {2, 3}}));
}

}  // namespace
}  // namespace dustagg
