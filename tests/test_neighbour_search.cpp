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

#include "contact_slots.hpp"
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

// Particles at x with velocities v (none: at rest) in groups, stored in reverse order so that stored and
// original indices differ (or row k holding particle original_at[k]).
kernels::ParticleViews<Space> particle_views(const std::vector<Vec3>& x, const std::vector<int>& group, const std::vector<Vec3>& v = {},
                                             const std::vector<int>& original_at = {}) {
  const int n = static_cast<int>(x.size());
  kernels::ParticleViews<Space> p;
  p.x = kernels::ViewOf<Space, double* [3]>("x", n);
  p.v = kernels::ViewOf<Space, double* [3]>("v", n);
  p.id = kernels::ViewOf<Space, int*>("id", n);
  p.group = kernels::ViewOf<Space, int*>("group", n);
  auto hx = Kokkos::create_mirror_view(p.x);
  auto hv = Kokkos::create_mirror_view(p.v);
  auto hid = Kokkos::create_mirror_view(p.id);
  auto hgroup = Kokkos::create_mirror_view(p.group);
  for (int k = 0; k < n; ++k) {
    const int original = original_at.empty() ? n - 1 - k : original_at[k];
    for (int d = 0; d < 3; ++d) hx(k, d) = x[original][d], hv(k, d) = v.empty() ? 0.0 : v[original][d];
    hid(k) = original, hgroup(k) = group[original];
  }
  Kokkos::deep_copy(p.x, hx), Kokkos::deep_copy(p.v, hv), Kokkos::deep_copy(p.id, hid), Kokkos::deep_copy(p.group, hgroup);
  return p;
}

// The candidates of a search as original-id pairs, each list checked to be sorted by id as the contact
// update relies on.
Pairs candidate_pairs(const kernels::NeighbourSearch<Space>& search, const kernels::ParticleViews<Space>& p) {
  const int n = static_cast<int>(p.id.extent(0));
  auto hid = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), p.id);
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

Pairs searched(const std::vector<Vec3>& x, const std::vector<int>& group, double reach) {
  const kernels::ParticleViews<Space> p = particle_views(x, group);
  kernels::NeighbourSearch<Space> search;
  search.search(static_cast<int>(x.size()), p, reach, reach, std::numeric_limits<double>::infinity(), 0);
  return candidate_pairs(search, p);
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

// The search's test for searching again, in units of the skin: two fast projectiles far apart may each
// move more than half a skin, and every pair that could have met unseen still forces a search.
TEST(NeighbourSearch, FastMoversFarApartKeepTheCandidatesLongerButNoPairCanMeetUnseen) {
  const auto moves = [](double f1, double f2, double s1, double s2) { return kernels::TopMoves{f1 * f1, f2 * f2, s1 * s1, s2 * s2}; };
  EXPECT_TRUE(moves(0.6, 0.6, 0.1, 0.05).candidates_hold(1.0, 5.0));   // two movers, far apart: 1.2 < 5
  EXPECT_FALSE(moves(0.6, 0.6, 0.1, 0.05).candidates_hold(1.0, 1.0));  // ... but close: they may meet
  EXPECT_FALSE(moves(0.6, 0.0, 0.45, 0.0).candidates_hold(1.0, 5.0));  // a mover and a slow one: 1.05
  EXPECT_FALSE(moves(0.1, 0.0, 0.6, 0.5).candidates_hold(1.0, 5.0));   // two slow ones: 1.1
  EXPECT_TRUE(moves(0.3, 0.0, 0.6, 0.3).candidates_hold(1.0, 0.0));    // any two: 0.9, whatever the gap
  // Merging partial results keeps the two largest of each kind.
  kernels::TopMoves a = moves(0.5, 0.2, 0.3, 0.1), b = moves(0.4, 0.1, 0.35, 0.0);
  a += b;
  EXPECT_EQ(a.fast1, 0.5 * 0.5);
  EXPECT_EQ(a.fast2, 0.4 * 0.4);
  EXPECT_EQ(a.slow1, 0.35 * 0.35);
  EXPECT_EQ(a.slow2, 0.3 * 0.3);
}

// The search marks the particles faster than the threshold and measures the gap between movers of one
// group that are not candidates; a mover of another group at the same place does not shorten it.
TEST(NeighbourSearch, MarksTheFastMoversAndMeasuresTheirGapWithinEachGroup) {
  const std::vector<Vec3> x{Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 7, 0), Vec3(0.5, 0.5, 0), Vec3(10.2, 0, 0)};
  const std::vector<Vec3> v{Vec3(0, -20, 0), Vec3(0, -20, 0), Vec3(0.1, 0, 0), Vec3(0, 0, 30), Vec3(0, -20, 0)};
  const std::vector<int> group{0, 0, 0, 0, 1};  // particle 4 sits 0.2 from particle 1, in another group
  const kernels::ParticleViews<Space> p = particle_views(x, group, v);
  kernels::NeighbourSearch<Space> search;
  search.search(static_cast<int>(x.size()), p, 1.0, 0.25, 5.0, 0);
  EXPECT_EQ(search.movers.count, 4);  // all but particle 2
  // Movers of group 0: particles 0, 1 and 3. The closest two, 0 and 3, are candidates (sqrt(0.5) apart,
  // within the reach of 1), so the gap is that of the closest two further apart, 1 and 3.
  EXPECT_NEAR(search.movers.gap_m, (x[1] - x[3]).norm() - 0.25, 1e-14);
  auto flags = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.movers.is_mover);
  EXPECT_EQ((std::vector<int>{flags(0), flags(1), flags(2), flags(3), flags(4)}), (std::vector<int>{1, 1, 0, 1, 1}));
}

// A search around the movers: the slow particles that moved 0.3 or more join them, and every pair is a
// candidate when its two particles were within reach at their own search positions, the movers' now
// their present ones, the others' those of the first search. Twenty movers in one corner (so that movers
// pair with movers too), with ids among the others' (so that pairs with a mover sit in the rows of
// both), in two groups, all moved by 0.4, and the slow ones by up to 0.35 (0.2 on each axis), so that
// some join and pairs within reach at the present positions differ.
TEST(NeighbourSearch, ASearchAroundTheMoversFindsTheirPairsAtTheSearchPositions) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-4.0, 4.0), corner(-4.0, -2.5), jitter(-0.2, 0.2);
  const int n = 500, movers = 20;
  const auto is_mover = [](int k) { return k % 25 == 12; };
  std::vector<Vec3> x(n), v(n, Vec3::Zero());
  std::vector<int> group(n);
  for (int k = 0; k < n; ++k) {
    x[k] = is_mover(k) ? Vec3(corner(rng), corner(rng), corner(rng)) : Vec3(u(rng), u(rng), u(rng));
    group[k] = k % 7 == 0 ? 1 : 0;
    if (is_mover(k)) v[k] = Vec3(30.0, 0.0, 0.0);
  }
  const kernels::ParticleViews<Space> p = particle_views(x, group, v);
  kernels::NeighbourSearch<Space> search;
  search.search(n, p, 1.0, 0.25, 5.0, 0);
  ASSERT_EQ(search.movers.count, movers);
  kernels::ContactSlots<Space> slots(n);  // no contacts: every candidate is free
  search.list_free(n, 0.25, p.id, slots, /*changed_only=*/false);
  std::vector<Vec3> now(n), at_search(n);
  int joining = 0;
  for (int k = 0; k < n; ++k) {
    now[k] = x[k] + (is_mover(k) ? Vec3(0.4, 0.1, -0.1) : Vec3(jitter(rng), jitter(rng), jitter(rng)));
    const bool joins = !is_mover(k) && (now[k] - x[k]).squaredNorm() >= 0.3 * 0.3;
    at_search[k] = is_mover(k) || joins ? now[k] : x[k];
    joining += joins;
  }
  ASSERT_GT(joining, 5);
  auto hx = Kokkos::create_mirror_view(p.x);
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) hx(n - 1 - k, d) = now[k][d];  // stored in reverse order
  Kokkos::deep_copy(p.x, hx);
  search.search_around_movers(n, p, 1.0, 0.25, 5.0, 0.3 * 0.3, slots.changed, 0);
  const Pairs expected = brute_force(at_search, group, 1.0);
  EXPECT_EQ(candidate_pairs(search, p), expected);
  EXPECT_NE(brute_force(now, group, 1.0), expected);  // the present positions would give other pairs
  int mover_pairs = 0, slow_first = 0;  // pairs of two movers; pairs of a mover and a slow one of lower id
  for (const auto& [a, b] : expected) mover_pairs += is_mover(a) && is_mover(b), slow_first += !is_mover(a) && is_mover(b);
  EXPECT_GT(mover_pairs, 5);
  EXPECT_GT(slow_first, 5);
  EXPECT_EQ(search.searches_around_movers, 1);
  // Those that joined are slow and count as slow again; the fast ones stay movers.
  EXPECT_EQ(search.movers.count, movers);
  auto flags = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.movers.is_mover);
  for (int k = 0; k < n; ++k) ASSERT_EQ(flags(k) != 0, is_mover(k)) << "particle " << k;
  // The movers' search positions are their present ones, the others' are kept.
  auto hat = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.x_at_search);
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) ASSERT_EQ(hat(n - 1 - k, d), at_search[k][d]) << "particle " << k;
  // Listing the free candidates of the flagged particles alone gives every particle's list, gap and
  // mover flag as listing them all again does; and not every particle was flagged.
  int flagged = 0;
  for (int k = 0; k < n; ++k) flagged += slots.changed(k) != 0;
  EXPECT_GT(flagged, movers + joining);
  EXPECT_LT(flagged, n / 2);
  search.list_free(n, 0.25, p.id, slots, /*changed_only=*/true);
  const auto free_lists = [&] {
    std::vector<std::vector<double>> out(n);
    for (int k = 0; k < n; ++k) {
      out[k] = {static_cast<double>(search.free_count(k)), search.free_gap(k), static_cast<double>(search.free_near_mover(k))};
      for (int c = 0; c < search.free_count(k); ++c) out[k].push_back(search.free_candidates(k, c));
    }
    return out;
  };
  const auto flagged_only = free_lists();
  search.list_free(n, 0.25, p.id, slots, /*changed_only=*/false);
  EXPECT_EQ(flagged_only, free_lists());
}

// The look for new touching pairs after the particles moved since the search: every pair that touches
// now, and no other, however far each particle moved within the largest move. Each moves by 0.6 to 1 of
// the largest move, in a random direction, so that some pairs that touch now were more than one largest
// move apart at the search: only the two moves together closed them, and a look bounded by the largest
// move alone (not the particle's own move plus its partner's) misses them.
TEST(NeighbourSearch, TheNewTouchingPairsAreThoseThatTouchNowWhateverEachMoved) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-4.0, 4.0), fraction(0.6, 1.0);
  std::normal_distribution<double> direction(0.0, 1.0);
  const int n = 600;
  const double touch = 0.8, skin = 0.2, largest_move = 0.5 * skin;  // two moves together at most a skin
  std::vector<Vec3> x(n), now(n);
  for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
  const std::vector<int> group(n, 0);
  const kernels::ParticleViews<Space> p = particle_views(x, group);
  kernels::NeighbourSearch<Space> search;
  search.search(n, p, touch + skin, touch, std::numeric_limits<double>::infinity(), 0);
  double most2 = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec3 d(direction(rng), direction(rng), direction(rng));
    now[k] = x[k] + fraction(rng) * largest_move * d.normalized();
    most2 = std::max(most2, (now[k] - x[k]).squaredNorm());
  }
  auto hx = Kokkos::create_mirror_view(p.x);
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) hx(n - 1 - k, d) = now[k][d];  // stored in reverse order
  Kokkos::deep_copy(p.x, hx);
  search.largest_move2 = search.slow_move2 = most2;  // as the predictor measures them
  const kernels::ContactSlots<Space> no_contacts(n);
  const kernels::ViewOf<Space, int> broken("broken");
  search.filter(n, p, touch, no_contacts, broken, 1);

  auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.new_pair_count);
  auto partners = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.new_partners);
  Pairs found;
  for (int k = 0; k < n; ++k)
    for (int f = 0; f < count(k); ++f) {
      const int a = n - 1 - k, b = n - 1 - partners(k, f);  // original indices
      found.emplace(std::min(a, b), std::max(a, b));
    }
  const Pairs expected = brute_force(now, group, touch);
  EXPECT_EQ(found, expected);
  int closed_by_both = 0;
  for (const auto& [a, b] : expected) closed_by_both += (x[a] - x[b]).norm() - touch > std::sqrt(most2);
  EXPECT_GT(closed_by_both, 0);
}

// The look bounded by the blocks' moves (host backends, where the corrector measures them): particles
// stored along x, so that a block of rows is a slab (as a Morton order makes it a compact piece), and
// those of every other block moved (0.6 to 1 of the largest move, as above), the others still, as in a
// cake where a few places shake. Every pair that touches now is found, also the pairs listed by a still
// particle whose partner moved in another block (bounding the partner by the particle's own block alone
// misses them); and after the rows are permuted (reversed: the still particles' rows then hold the
// movers' blocks), the blocks' moves, measured in the old order, are not used (using them misses pairs).
TEST(NeighbourSearch, TheLookBoundedByTheBlocksMovesFindsEveryNewPairAndAPermutationRetiresThem) {
  if (!kernels::particles_in_lanes<Space>()) GTEST_SKIP() << "this backend's corrector measures no moves per block";
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-4.0, 4.0), fraction(0.6, 1.0);
  std::normal_distribution<double> direction(0.0, 1.0);
  const int n = 10 * kernels::rows_per_move_block;
  const double touch = 0.8, skin = 0.2, largest_move = 0.5 * skin;
  std::vector<Vec3> x(n), now(n);
  for (Vec3& p : x) p = Vec3(u(rng), u(rng), u(rng));
  std::vector<int> along_x(n);
  for (int k = 0; k < n; ++k) along_x[k] = k;
  std::sort(along_x.begin(), along_x.end(), [&](int a, int b) { return x[a].x() < x[b].x(); });
  const std::vector<int> group(n, 0);
  const kernels::ParticleViews<Space> p = particle_views(x, group, {}, along_x);
  kernels::NeighbourSearch<Space> search;
  search.search(n, p, touch + skin, touch, std::numeric_limits<double>::infinity(), 0);
  std::vector<int> row_of(n);
  for (int k = 0; k < n; ++k) row_of[along_x[k]] = k;
  double most2 = 0.0;
  std::vector<double> block_most2(kernels::move_blocks(n), 0.0);
  for (int k = 0; k < n; ++k) {
    const Vec3 d(direction(rng), direction(rng), direction(rng));
    const bool moves = row_of[k] / kernels::rows_per_move_block % 2 == 1;  // every other block
    now[k] = moves ? Vec3(x[k] + fraction(rng) * largest_move * d.normalized()) : x[k];
    most2 = std::max(most2, (now[k] - x[k]).squaredNorm());
  }
  const auto set_positions = [&](const kernels::ParticleViews<Space>& views, const std::vector<int>& original_at) {
    auto hx = Kokkos::create_mirror_view(views.x);
    for (int k = 0; k < n; ++k)
      for (int d = 0; d < 3; ++d) hx(k, d) = now[original_at[k]][d];
    Kokkos::deep_copy(views.x, hx);
  };
  set_positions(p, along_x);
  auto block_move = Kokkos::create_mirror_view(search.block_move_m);
  for (int k = 0; k < n; ++k)
    block_most2[k / kernels::rows_per_move_block] =
        std::max(block_most2[k / kernels::rows_per_move_block], (now[along_x[k]] - x[along_x[k]]).squaredNorm());
  for (int b = 0; b < kernels::move_blocks(n); ++b) block_move(b) = std::sqrt(block_most2[b]);
  Kokkos::deep_copy(search.block_move_m, block_move);
  search.block_moves_valid = true;                     // as the corrector in lanes leaves them
  search.largest_move2 = search.slow_move2 = most2;     // and the predictor the largest move
  const kernels::ContactSlots<Space> no_contacts(n);
  const kernels::ViewOf<Space, int> broken("broken");
  const auto found_pairs = [&](const kernels::ParticleViews<Space>& views) {
    search.filter(n, views, touch, no_contacts, broken, 1);
    auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.new_pair_count);
    auto partners = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), search.new_partners);
    auto id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), views.id);
    Pairs found;
    for (int k = 0; k < n; ++k)
      for (int f = 0; f < count(k); ++f) found.emplace(std::min(id(k), id(partners(k, f))), std::max(id(k), id(partners(k, f))));
    return found;
  };
  const Pairs expected = brute_force(now, group, touch);
  EXPECT_EQ(found_pairs(p), expected);
  int across_blocks = 0;
  for (const auto& [a, b] : expected) {
    const int lower_row = row_of[a], other_row = row_of[b];  // a < b: a's row lists the pair
    across_blocks += block_most2[lower_row / kernels::rows_per_move_block] == 0.0 &&
                     lower_row / kernels::rows_per_move_block != other_row / kernels::rows_per_move_block && (x[a] - x[b]).norm() >= touch;
  }
  EXPECT_GT(across_blocks, 0);

  // Rows reversed: row k takes row n - 1 - k's particle, candidates and all.
  std::vector<int> reversed(along_x.rbegin(), along_x.rend());
  const kernels::ParticleViews<Space> q = particle_views(x, group, {}, reversed);
  set_positions(q, reversed);
  kernels::ViewOf<Space, int*> from("from", n), to("to", n), spare_counts;
  kernels::ViewOf<Space, int**> spare_lists;
  auto host_from = Kokkos::create_mirror_view(from);
  for (int k = 0; k < n; ++k) host_from(k) = n - 1 - k;  // its own inverse
  Kokkos::deep_copy(from, host_from), Kokkos::deep_copy(to, host_from);
  search.permute(n, from, to, spare_lists, spare_counts);
  kernels::ViewOf<Space, double* [3]> spare_rows;
  kernels::permute_rows<Space>(search.x_at_search, spare_rows, from, n);  // as the engine's locality sort
  EXPECT_EQ(found_pairs(q), expected);
}

}  // namespace
}  // namespace dustagg
