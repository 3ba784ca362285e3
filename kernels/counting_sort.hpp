// A counting sort on the device: elements counted into bins, then listed bin by bin (the cell grid's of
// the candidate search and the locality sort's). Its buffers are kept from one sort to the next, so a
// sort allocates nothing once they have their size (Kokkos::BinSort allocated six views each time: on a
// GPU, six cudaMallocs every locality sort).
#pragma once

#include "views.hpp"

namespace dustagg::kernels {

// One step of an insertion sort: puts `value` into slot u of a list whose slots lo .. u - 1 are in the
// order before(a, b), moving the entries it comes before up by one (slot(k) gives slot k's reference).
template <class Slot, class Before>
KOKKOS_INLINE_FUNCTION void insert_in_order(const Slot& slot, int lo, int u, int value, const Before& before) {
  for (; u > lo && before(value, slot(u - 1)); --u) slot(u) = slot(u - 1);
  slot(u) = value;
}

// How many neighbours k, k + 1 of the elements 0 .. count - 1 stand against the order before(i, j) (a
// strict total order): none where sorting them would move nothing.
template <class Space, class Before>
int out_of_order(int count, const Before& before) {
  int found_out_of_order = 0;
  Kokkos::parallel_reduce(
      "dustagg::out_of_order", Kokkos::RangePolicy<Space>(0, count > 1 ? count - 1 : 0),
      KOKKOS_LAMBDA(const int k, int& found) { found += before(k, k + 1) ? 0 : 1; }, found_out_of_order);
  return found_out_of_order;
}

template <class Space>
struct CountingSort {
  // Bin b holds the elements order(start(b)) .. order(start(b + 1) - 1).
  ViewOf<Space, int*> start, fill, order;

  // Lists the elements 0 .. count - 1 by bin_of(i), a bin in [0, bins); within a bin in the order the
  // atomics give (no fixed one). capacity (at least count): order's extent, kept while it does not change.
  template <class BinOf>
  void sort(int count, int capacity, int bins, const BinOf& bin_of) {
    ensure_extent(start, "bin_start", bins + 1), ensure_extent(fill, "bin_fill", bins), ensure_extent(order, "bin_order", capacity);
    const auto first = start, filled = fill, listed = order;
    Kokkos::deep_copy(first, 0);
    Kokkos::deep_copy(filled, 0);
    Kokkos::parallel_for(
        "dustagg::bin_count", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int i) { Kokkos::atomic_add(&first(bin_of(i) + 1), 1); });
    Kokkos::parallel_scan(
        "dustagg::bin_offsets", Kokkos::RangePolicy<Space>(0, bins + 1), KOKKOS_LAMBDA(const int b, int& sum, const bool final) {
          const int here = first(b);
          sum += here;
          if (final) first(b) = sum;
        });
    Kokkos::parallel_for(
        "dustagg::bin_fill", Kokkos::RangePolicy<Space>(0, count), KOKKOS_LAMBDA(const int i) {
          const int b = bin_of(i);
          listed(first(b) + Kokkos::atomic_fetch_add(&filled(b), 1)) = i;
        });
  }

  // Then orders each of the `bins` bins by before(i, j), a strict total order on the elements, so that
  // the whole order depends on it alone (bins must follow it: i before j in a lower bin).
  template <class Before>
  void order_within_bins(int bins, const Before& before) {
    const auto first = start, listed = order;
    Kokkos::parallel_for(
        "dustagg::order_within_bins", Kokkos::RangePolicy<Space>(0, bins), KOKKOS_LAMBDA(const int b) {
          const auto slot = [&](int u) -> int& { return listed(u); };
          for (int u = first(b) + 1; u < first(b + 1); ++u) insert_in_order(slot, first(b), u, listed(u), before);  // bins hold a few
        });
  }
};

}  // namespace dustagg::kernels
