// The device counting sort (kernels/counting_sort.hpp) and the locality sort's orders built on it, on this
// build's default execution space, against std::sort: elements by key, ties by id, whatever order they
// come in; and a second sort of the same size allocates nothing (its buffers are kept).
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "counting_sort.hpp"
#include "locality_sort.hpp"

namespace dustagg {
namespace {

using Space = Kokkos::DefaultExecutionSpace;

template <class T>
kernels::ViewOf<Space, T*> device_copy(const std::vector<T>& values, const char* label) {
  kernels::ViewOf<Space, T*> view(std::string(label), values.size());
  auto host = Kokkos::create_mirror_view(view);
  for (std::size_t k = 0; k < values.size(); ++k) host(k) = values[k];
  Kokkos::deep_copy(view, host);
  return view;
}

template <class View>
std::vector<int> first(const View& view, int count) {
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  return std::vector<int>(host.data(), host.data() + count);
}

// Sorts elements 0 .. n - 1 by key (0 .. 199, in `bins` bins) and then id (a free function: CUDA allows no
// device lambda inside a test's private body).
void sort_by_key_then_id(kernels::CountingSort<Space>& sort, int n, int capacity, int bins, const kernels::ViewOf<Space, int*>& key,
                         const kernels::ViewOf<Space, int*>& id) {
  sort.sort(n, capacity, bins, KOKKOS_LAMBDA(const int i) { return key(i) * bins / 200; });
  sort.order_within_bins(bins, KOKKOS_LAMBDA(const int a, const int b) { return key(a) < key(b) || (key(a) == key(b) && id(a) < id(b)); });
}

// 3000 elements, keys drawn from 200 values (so that bins hold several and keys tie), ids a permutation.
TEST(CountingSort, OrdersByKeyThenIdWhateverTheInputOrderAndKeepsItsBuffers) {
  const int n = 3000;
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> key_value(0, 199);
  std::vector<int> keys(n), ids(n);
  for (int& k : keys) k = key_value(rng);
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);
  std::vector<int> expected(n);
  std::iota(expected.begin(), expected.end(), 0);
  std::sort(expected.begin(), expected.end(), [&](int a, int b) { return keys[a] < keys[b] || (keys[a] == keys[b] && ids[a] < ids[b]); });

  const auto key = device_copy(keys, "key");
  const auto id = device_copy(ids, "id");
  kernels::CountingSort<Space> sort;
  const int bins = 64;  // a monotone map of the keys onto fewer bins
  const auto sort_once = [&] { sort_by_key_then_id(sort, n, n + 10, bins, key, id); };
  sort_once();
  EXPECT_EQ(first(sort.order, n), expected);
  EXPECT_EQ(sort.order.extent(0), static_cast<std::size_t>(n + 10));
  const int* kept = sort.order.data();
  sort_once();
  EXPECT_EQ(first(sort.order, n), expected);
  EXPECT_EQ(sort.order.data(), kept) << "a sort of the same size allocated anew";
}

// n particles at random in a cube of 6 (cells of 1 hold about two), ids a random permutation.
struct Scattered {
  std::vector<double> x;  // x, y, z of each
  std::vector<int> ids;
};
Scattered scattered(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 6.0);
  Scattered out{std::vector<double>(3 * n), std::vector<int>(n)};
  for (double& c : out.x) c = u(rng);
  std::iota(out.ids.begin(), out.ids.end(), 0);
  std::shuffle(out.ids.begin(), out.ids.end(), rng);
  return out;
}

kernels::ViewOf<Space, double* [3]> positions_of(const std::vector<double>& x) {
  const int n = static_cast<int>(x.size() / 3);
  kernels::ViewOf<Space, double* [3]> view("x", n);
  auto host = Kokkos::create_mirror_view(view);
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) host(k, d) = x[3 * k + d];
  Kokkos::deep_copy(view, host);
  return view;
}

// The first `count` contacts (first particles ci, second cj) in the locality sort's order: by first
// particle, ties by the partner's original id.
std::vector<int> contacts_in_order(const std::vector<int>& ci, const std::vector<int>& cj, const std::vector<int>& ids, int count) {
  std::vector<int> order(count);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return ci[a] < ci[b] || (ci[a] == ci[b] && ids[cj[a]] < ids[cj[b]]); });
  return order;
}

// The locality sort: particles along the Morton curve of their cells, ties (particles in one cell) by
// original id; contacts by their first particle, ties by the partner's original id.
TEST(CountingSort, TheLocalitySortOrdersParticlesByCellThenIdAndContactsByFirstParticleThenPartner) {
  const int n = 400;
  std::mt19937_64 rng(9);
  const Scattered sample = scattered(n, 9);
  const std::vector<double>& x = sample.x;
  const std::vector<int>& ids = sample.ids;
  const auto id = device_copy(ids, "id");
  kernels::LocalitySort<Space> locality;
  ASSERT_TRUE(locality.order_particles(n, positions_of(x), id, 1.0, 0));  // cells of 1: about two particles each
  // The expected order from the definition: Morton key of the cell (all cells are at 0..5, so the
  // lowest cell is 0), then original id.
  const auto key = [&](int k) {
    std::uint64_t m = 0;
    for (int d = 0; d < 3; ++d) m |= kernels::spread_bits(static_cast<std::uint64_t>(x[3 * k + d])) << d;
    return m;
  };
  std::vector<int> expected(n);
  std::iota(expected.begin(), expected.end(), 0);
  std::sort(expected.begin(), expected.end(), [&](int a, int b) { return key(a) < key(b) || (key(a) == key(b) && ids[a] < ids[b]); });
  ASSERT_EQ(first(locality.from, n), expected);
  auto to = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), locality.to);
  for (int k = 0; k < n; ++k) ASSERT_EQ(to(expected[k]), k);

  // Distinct pairs of two particles, as contacts are: the order of the contacts is then unique.
  std::vector<int> ci(900), cj(900);
  std::uniform_int_distribution<int> particle(0, n - 1);
  std::set<std::pair<int, int>> made;
  for (std::size_t c = 0; c < ci.size(); ++c) {
    do ci[c] = particle(rng), cj[c] = particle(rng);
    while (ci[c] == cj[c] || !made.insert({ci[c], cj[c]}).second);
  }
  const int n_contacts = 800;  // of a capacity of 900
  locality.order_contacts(n, n_contacts, 900, device_copy(ci, "ci"), device_copy(cj, "cj"), id, 0);
  EXPECT_EQ(first(locality.contact_from, n_contacts), contacts_in_order(ci, cj, ids, n_contacts));
}

// A sort of rows that stand in order already reports that nothing moves and leaves its orders as they
// were (the engine then moves no row); one pair out of order, by cell or only by id, and it sorts, unless
// that one is tolerated.
TEST(CountingSort, TheLocalitySortSaysWhenNoRowWouldMove) {
  const int n = 400;
  const Scattered sample = scattered(n, 11);
  const std::vector<double>& x = sample.x;
  const std::vector<int>& ids = sample.ids;
  kernels::LocalitySort<Space> locality;
  ASSERT_TRUE(locality.order_particles(n, positions_of(x), device_copy(ids, "id"), 1.0, 0));
  const std::vector<int> from = first(locality.from, n);
  // The rows as that sort stores them.
  std::vector<double> stored_x(3 * n);
  std::vector<int> stored_ids(n);
  for (int k = 0; k < n; ++k) {
    stored_ids[k] = ids[from[k]];
    for (int d = 0; d < 3; ++d) stored_x[3 * k + d] = x[3 * from[k] + d];
  }
  EXPECT_FALSE(locality.order_particles(n, positions_of(stored_x), device_copy(stored_ids, "id"), 1.0, 0));
  EXPECT_EQ(first(locality.from, n), from) << "a sort that moves nothing rewrote the order";

  const auto cell = [&](int k, int d) { return static_cast<int>(stored_x[3 * k + d]); };
  const auto same_cell = [&](int k) { return cell(k, 0) == cell(k + 1, 0) && cell(k, 1) == cell(k + 1, 1) && cell(k, 2) == cell(k + 1, 2); };
  for (const bool tie : {true, false}) {  // rows k and k + 1 exchanged: of one cell (ordered by id alone), of two
    int k = 0;
    while (k + 1 < n && same_cell(k) != tie) ++k;
    ASSERT_LT(k + 1, n);
    std::vector<double> swapped_x = stored_x;
    std::vector<int> swapped_ids = stored_ids;
    std::swap(swapped_ids[k], swapped_ids[k + 1]);
    for (int d = 0; d < 3; ++d) std::swap(swapped_x[3 * k + d], swapped_x[3 * (k + 1) + d]);
    std::vector<int> expected(n);
    std::iota(expected.begin(), expected.end(), 0);
    std::swap(expected[k], expected[k + 1]);
    // One neighbouring pair out of order: left as it stands where one is tolerated, sorted where none is.
    const std::vector<int> last_order = first(locality.from, n);
    EXPECT_FALSE(locality.order_particles(n, positions_of(swapped_x), device_copy(swapped_ids, "id"), 1.0, 1)) << "tie " << tie;
    EXPECT_EQ(first(locality.from, n), last_order) << "tie " << tie << ": a sort that moves nothing rewrote the order";
    EXPECT_TRUE(locality.order_particles(n, positions_of(swapped_x), device_copy(swapped_ids, "id"), 1.0, 0)) << "tie " << tie;
    EXPECT_EQ(first(locality.from, n), expected) << "tie " << tie;
  }

  // Contacts by first particle, ties by the partner's id: in order, then one appended out of order.
  const auto stored_id = device_copy(stored_ids, "id");
  std::vector<int> ci, cj;
  for (int i = 0; i + 3 < n; i += 2)
    for (int j = i + 1; j <= i + 3; ++j) ci.push_back(i), cj.push_back(j);
  std::vector<int> sorted_ci, sorted_cj;
  for (const int c : contacts_in_order(ci, cj, stored_ids, static_cast<int>(ci.size()))) sorted_ci.push_back(ci[c]), sorted_cj.push_back(cj[c]);
  const int n_contacts = static_cast<int>(sorted_ci.size());
  sorted_ci.push_back(0), sorted_cj.push_back(n - 1);  // a contact made since: first particle 0, at the end
  const int capacity = n_contacts + 1;
  EXPECT_FALSE(locality.order_contacts(n, n_contacts, capacity, device_copy(sorted_ci, "ci"), device_copy(sorted_cj, "cj"), stored_id, 0));
  EXPECT_FALSE(locality.order_contacts(n, n_contacts + 1, capacity, device_copy(sorted_ci, "ci"), device_copy(sorted_cj, "cj"), stored_id, 1));
  ASSERT_TRUE(locality.order_contacts(n, n_contacts + 1, capacity, device_copy(sorted_ci, "ci"), device_copy(sorted_cj, "cj"), stored_id, 0));
  EXPECT_EQ(first(locality.contact_from, n_contacts + 1), contacts_in_order(sorted_ci, sorted_cj, stored_ids, n_contacts + 1));
}

}  // namespace
}  // namespace dustagg
