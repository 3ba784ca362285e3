// The contact slots (kernels/contact_slots.hpp): rebuilt from a contact list, and updated in place after
// contacts broke (and the list closed up, contact_update.hpp) and formed, each particle's slots list its contacts in partner original id order with
// the partner's stored index (-1 - index where the particle is the contact's second): the order the
// gather adds them in, which the reference engine's bits depend on. The expected slots are sorted here
// from the list itself.
#include "kokkos_compat.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "contact_slots.hpp"
#include "contact_update.hpp"
#include "effect_set.hpp"

namespace dustagg {
namespace {

using Space = Kokkos::DefaultHostExecutionSpace;
using Arrays = kernels::ContactArrays<Space, FullViscoelastic>;
using Pair = std::pair<int, int>;  // stored indices, the lower original id first

constexpr int max_contacts = kernels::slots_per_particle;

struct Sample {
  std::vector<int> id;  // original id of each stored index
  kernels::ViewOf<Space, int*> id_view;
};

// n particles whose original ids are a shuffle of 0 .. n - 1, so that id order is not storage order.
Sample sample(int n, std::mt19937_64& rng) {
  Sample s;
  s.id.resize(n);
  std::iota(s.id.begin(), s.id.end(), 0);
  std::shuffle(s.id.begin(), s.id.end(), rng);
  s.id_view = kernels::ViewOf<Space, int*>("id", n);
  for (int k = 0; k < n; ++k) s.id_view(k) = s.id[k];
  return s;
}

// `count` new pairs not in `taken` (which they join), none giving a particle more than `limit` contacts.
std::vector<Pair> new_pairs(const Sample& s, int count, int limit, std::set<Pair>& taken, std::vector<int>& per_particle,
                            std::mt19937_64& rng) {
  const int n = static_cast<int>(s.id.size());
  std::uniform_int_distribution<int> any(0, n - 1);
  std::vector<Pair> out;
  while (static_cast<int>(out.size()) < count) {
    int i = any(rng), j = any(rng);
    if (i == j || per_particle[i] >= limit || per_particle[j] >= limit) continue;
    if (s.id[i] > s.id[j]) std::swap(i, j);
    if (!taken.insert({i, j}).second) continue;
    ++per_particle[i], ++per_particle[j];
    out.push_back({i, j});
  }
  return out;
}

Arrays arrays_of(const std::vector<Pair>& pairs, int capacity) {
  Arrays a(capacity);
  for (std::size_t c = 0; c < pairs.size(); ++c) a.ci(c) = pairs[c].first, a.cj(c) = pairs[c].second;
  return a;
}

// Particle k's slots as they must be: (contact, partner as stored) in partner original id order.
std::vector<Pair> expected_slots(const std::vector<Pair>& pairs, const Sample& s, int k) {
  std::vector<std::pair<int, Pair>> mine;  // (partner id, (contact, stored partner))
  for (std::size_t c = 0; c < pairs.size(); ++c) {
    const auto [i, j] = pairs[c];
    if (i == k) mine.push_back({s.id[j], {static_cast<int>(c), j}});
    if (j == k) mine.push_back({s.id[i], {static_cast<int>(c), -1 - i}});
  }
  std::sort(mine.begin(), mine.end());
  std::vector<Pair> out;
  for (const auto& m : mine) out.push_back(m.second);
  return out;
}

void expect_slots(const kernels::ContactSlots<Space>& slots, const std::vector<Pair>& pairs, const Sample& s, const char* what) {
  for (int k = 0; k < static_cast<int>(s.id.size()); ++k) {
    const std::vector<Pair> want = expected_slots(pairs, s, k);
    ASSERT_EQ(slots.count(k), static_cast<int>(want.size())) << what << ": particle " << k;
    for (int u = 0; u < slots.count(k); ++u) {
      EXPECT_EQ(slots.slot(k, u), want[u].first) << what << ": particle " << k << ", slot " << u;
      EXPECT_EQ(slots.partner(k, u), want[u].second) << what << ": particle " << k << ", slot " << u;
    }
  }
}

// The list after the contacts at `broken` (ascending) left it and it closed up: the survivors from
// kept = size - broken on take the broken places below kept, in order; nothing else moves.
std::vector<Pair> closed_up(const std::vector<Pair>& pairs, const std::vector<int>& broken) {
  const std::size_t kept = pairs.size() - broken.size();
  std::vector<Pair> out(pairs.begin(), pairs.begin() + kept);
  std::size_t place = 0;
  for (std::size_t c = kept; c < pairs.size(); ++c) {
    if (std::binary_search(broken.begin(), broken.end(), static_cast<int>(c))) continue;
    out[broken[place++]] = pairs[c];
  }
  return out;
}

TEST(ContactSlots, UpdatedInPlaceAfterBreaksAndNewContactsTheyAreTheSlotsOfTheNewList) {
  std::mt19937_64 rng(7);
  const int n = 60, capacity = n * max_contacts / 2;
  const Sample s = sample(n, rng);
  for (int round = 0; round < 5; ++round) {
    std::set<Pair> taken;
    std::vector<int> per_particle(n, 0);
    // Up to 8 contacts a particle, so that new ones find room; some particles get several new ones.
    const std::vector<Pair> before = new_pairs(s, 150, 8, taken, per_particle, rng);
    kernels::ContactSlots<Space> slots(n);
    Arrays a = arrays_of(before, capacity);
    kernels::rebuild_slots<Space, FullViscoelastic>(n, static_cast<int>(before.size()), max_contacts, a, slots, s.id_view, 0);
    expect_slots(slots, before, s, "rebuilt");
    for (int k = 0; k < n; ++k) slots.changed(k) = 0;

    // A fifth break (listed in order), and the last contact in the last round, which then leaves no
    // survivor to move; each contact's geometry rows hold its index, to be followed. Then 12 new contacts
    // are appended.
    kernels::ContactGeometry<Space> g(capacity);
    std::vector<int> broken;
    std::set<int> touched;
    std::bernoulli_distribution breaks(0.2);
    for (std::size_t c = 0; c < before.size(); ++c) {
      g.distance(c) = g.radius(c) = g.normal(c, 0) = g.normal(c, 1) = g.normal(c, 2) = static_cast<double>(c);
      a.delta_old(c) = static_cast<double>(c);
      if (breaks(rng) || (round == 4 && c + 1 == before.size())) {
        g.broken_in_order(static_cast<int>(broken.size())) = static_cast<int>(c);
        broken.push_back(static_cast<int>(c));
        touched.insert(before[c].first), touched.insert(before[c].second);
        taken.erase(before[c]), --per_particle[before[c].first], --per_particle[before[c].second];
      }
    }
    const int n_broken = static_cast<int>(broken.size());
    kernels::drop_broken_slots<Space, FullViscoelastic>(n_broken, g.broken_in_order, a, slots);
    const int base = kernels::close_up_contacts<Space, FullViscoelastic>(static_cast<int>(before.size()), n_broken, a, g, slots);
    std::vector<Pair> after = closed_up(before, broken);
    ASSERT_EQ(base, static_cast<int>(after.size()));
    // Each contact's rows, history and geometry alike, came with it.
    std::vector<int> came_from(after.size());
    for (std::size_t c = 0; c < after.size(); ++c)
      came_from[c] = static_cast<int>(std::find(before.begin(), before.end(), after[c]) - before.begin());
    for (int c = 0; c < base; ++c) {
      ASSERT_EQ(Pair(a.ci(c), a.cj(c)), after[c]) << "contact " << c;
      const double from = came_from[c];
      EXPECT_EQ(a.delta_old(c), from) << "contact " << c;
      EXPECT_EQ(g.distance(c), from) << "contact " << c;
      EXPECT_EQ(g.radius(c), from) << "contact " << c;
      for (int d = 0; d < 3; ++d) EXPECT_EQ(g.normal(c, d), from) << "contact " << c;
    }
    for (const Pair& p : new_pairs(s, 12, max_contacts, taken, per_particle, rng)) {
      a.ci(static_cast<int>(after.size())) = p.first, a.cj(static_cast<int>(after.size())) = p.second;
      after.push_back(p);
      touched.insert(p.first), touched.insert(p.second);
    }
    const int overfull = kernels::insert_new_slots<Space, FullViscoelastic>(base, static_cast<int>(after.size()), max_contacts, a, slots, s.id_view);
    ASSERT_EQ(overfull, 0);
    expect_slots(slots, after, s, "updated in place");
    // Exactly the particles that lost or gained a contact are flagged, for their free candidates.
    for (int k = 0; k < n; ++k) EXPECT_EQ(slots.changed(k) != 0, touched.count(k) == 1) << "particle " << k;
  }
}

TEST(ContactSlots, AContactBeyondAParticlesCapacityIsReportedAndTheRebuildNamesTheParticle) {
  std::mt19937_64 rng(3);
  const int n = 8, limit = 3;
  const Sample s = sample(n, rng);
  // Particle 0 has `limit` contacts; a new one with it exceeds the limit.
  std::vector<Pair> pairs;
  const auto pair_of = [&](int i, int j) { return s.id[i] < s.id[j] ? Pair{i, j} : Pair{j, i}; };
  for (int j = 1; j <= limit; ++j) pairs.push_back(pair_of(0, j));
  kernels::ContactSlots<Space> slots(n);
  Arrays a = arrays_of(pairs, 16);
  kernels::rebuild_slots<Space, FullViscoelastic>(n, limit, limit, a, slots, s.id_view, 0);
  pairs.push_back(pair_of(0, limit + 1));
  a = arrays_of(pairs, 16);
  const int overfull = kernels::insert_new_slots<Space, FullViscoelastic>(limit, limit + 1, limit, a, slots, s.id_view);
  EXPECT_EQ(overfull, 1);
  try {
    kernels::rebuild_slots<Space, FullViscoelastic>(n, limit + 1, limit, a, slots, s.id_view, 42);
    ADD_FAILURE() << "the rebuild accepted a particle with more than " << limit << " contacts";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fmt::format("particle {} has more than {} contacts at step 42", s.id[0], limit)), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dustagg
