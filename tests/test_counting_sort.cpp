// The device counting sort (kernels/counting_sort.hpp) and the locality sort's orders built on it, on this
// build's default execution space, against std::sort: elements by key, ties by id, whatever order they
// come in; and a second sort of the same size allocates nothing (its buffers are kept).
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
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

// The locality sort: particles along the Morton curve of their cells, ties (particles in one cell) by
// original id; contacts by their first particle, ties by the partner's original id.
TEST(CountingSort, TheLocalitySortOrdersParticlesByCellThenIdAndContactsByFirstParticleThenPartner) {
  const int n = 400;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 6.0);
  std::vector<double> x(3 * n);
  for (double& c : x) c = u(rng);
  std::vector<int> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);
  kernels::ViewOf<Space, double* [3]> positions("x", n);
  auto hx = Kokkos::create_mirror_view(positions);
  for (int k = 0; k < n; ++k)
    for (int d = 0; d < 3; ++d) hx(k, d) = x[3 * k + d];
  Kokkos::deep_copy(positions, hx);
  const auto id = device_copy(ids, "id");
  kernels::LocalitySort<Space> locality;
  locality.order_particles(n, positions, id, 1.0);  // cells of 1: about two particles each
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

  std::vector<int> ci(900), cj(900);
  std::uniform_int_distribution<int> particle(0, n - 1);
  for (std::size_t c = 0; c < ci.size(); ++c) ci[c] = particle(rng), cj[c] = particle(rng);
  const int n_contacts = 800;  // of a capacity of 900
  std::vector<int> contacts(n_contacts);
  std::iota(contacts.begin(), contacts.end(), 0);
  std::sort(contacts.begin(), contacts.end(),
            [&](int a, int b) { return ci[a] < ci[b] || (ci[a] == ci[b] && ids[cj[a]] < ids[cj[b]]); });
  locality.order_contacts(n, n_contacts, 900, device_copy(ci, "ci"), device_copy(cj, "cj"), id);
  EXPECT_EQ(first(locality.contact_from, n_contacts), contacts);
}

}  // namespace
}  // namespace dustagg
