// The locality sort: every `interval` steps the particles are stored along a Morton curve of their
// cells, and the contacts by their first particle, so that a kernel's neighbours sit close in memory
// (samples come in growth order). Storage order changes no result: a contact keeps its lower original id
// first and every particle sums its contacts in original-id order. Everything runs on the device; this
// file gives the orders, and the engine moves its rows by them (views.hpp's permute_rows).
#pragma once

#include <Kokkos_Sort.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>

#include "views.hpp"

#include "physics/cell_index.hpp"

namespace dustagg::kernels {

KOKKOS_INLINE_FUNCTION std::uint64_t spread_bits(std::uint64_t v) {  // 21 bits -> every third bit
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

// Kokkos::BinSort's binning by key, with ties broken by an original id: the order it gives depends on the
// keys and ids alone, not on the order the elements came in (a resumed run, whose engine starts in the
// original order, then stores everything as the uninterrupted one does, and so sums its energies in the
// same order).
template <class KeyView, class TieView>
struct ThenById {
  Kokkos::BinOp1D<KeyView> bins;
  TieView tie;
  template <class Keys>
  KOKKOS_INLINE_FUNCTION int bin(Keys& keys, const int& i) const {
    return bins.bin(keys, i);
  }
  KOKKOS_INLINE_FUNCTION int max_bins() const { return bins.max_bins(); }
  template <class Keys, class I1, class I2>
  KOKKOS_INLINE_FUNCTION bool operator()(Keys& keys, I1& i1, I2& i2) const {
    return keys(i1) < keys(i2) || (keys(i1) == keys(i2) && tie(i1) < tie(i2));
  }
};

// The contacts' particle indices after the particles moved (old index -> to(old)).
template <class Space>
void renumber_contacts(int n_contacts, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& cj, const ViewOf<Space, int*>& to) {
  map_through<Space>(n_contacts, ci, to);
  map_through<Space>(n_contacts, cj, to);
}

template <class Space>
struct LocalitySort {
  static constexpr int interval = 50;

  ViewOf<Space, int*> from, to;  // particle row k comes from row from(k); to is the inverse
  ViewOf<Space, int*> contact_from;  // contact row c comes from row contact_from(c)
  ViewOf<Space, std::uint64_t*> keys;
  ViewOf<Space, int*> partner_id;

  // The order along the Morton curve of the cells of width `width_m`, ties by original id.
  void order_particles(int n, const ViewOf<Space, double* [3]>& x, const ViewOf<Space, int*>& id, double width_m) {
    const double width = width_m;
    std::int64_t lo[3];
    for (int a = 0; a < 3; ++a) {  // the lowest cell along each axis: the curve starts there
      lo[a] = 0;
      Kokkos::parallel_reduce(
          "dustagg::lowest_cell", Kokkos::RangePolicy<Space>(0, n),
          KOKKOS_LAMBDA(const int k, std::int64_t& low) {
            const std::int64_t c = cell_index(x(k, a), width);
            if (c < low) low = c;
          },
          Kokkos::Min<std::int64_t>(lo[a]));
    }
    const std::int64_t lo_x = lo[0], lo_y = lo[1], lo_z = lo[2];
    ensure_extent(keys, "morton_keys", n);
    const auto key_of = keys;
    std::uint64_t largest_key = 0;
    Kokkos::parallel_reduce(
        "dustagg::morton_keys", Kokkos::RangePolicy<Space>(0, n),
        KOKKOS_LAMBDA(const int k, std::uint64_t& largest) {
          const std::int64_t c[3] = {cell_index(x(k, 0), width) - lo_x, cell_index(x(k, 1), width) - lo_y,
                                     cell_index(x(k, 2), width) - lo_z};
          std::uint64_t key = 0;
          for (int a = 0; a < 3; ++a) key |= spread_bits(static_cast<std::uint64_t>(c[a] < 0x1fffff ? c[a] : 0x1fffff)) << a;
          key_of(k) = key;
          if (key > largest) largest = key;
        },
        Kokkos::Max<std::uint64_t>(largest_key));
    using KeyView = ViewOf<Space, std::uint64_t*>;
    using Comparison = ThenById<KeyView, ViewOf<Space, int*>>;
    Kokkos::BinSort<KeyView, Comparison> sort(keys, Comparison{Kokkos::BinOp1D<KeyView>(n, 0, std::max<std::uint64_t>(largest_key, 1)), id},
                                              /*sort_within_bins=*/true);
    sort.create_permute_vector();
    ensure_extent(from, "particle_order", n), ensure_extent(to, "particle_inverse", n);
    const auto order_from = from, order_to = to;
    const auto sorted = sort.get_permute_vector();  // new position -> old position
    Kokkos::parallel_for(
        "dustagg::particle_order", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) {
          order_from(k) = static_cast<int>(sorted(k));
          order_to(static_cast<int>(sorted(k))) = k;
        });
  }

  // The contacts (first particle ci, second cj, both stored indices) by their first particle, ties by the
  // partner's original id; capacity: the contact arrays' extent.
  void order_contacts(int n, int n_contacts, int capacity, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& cj,
                      const ViewOf<Space, int*>& id) {
    ensure_extent(contact_from, "contact_order", capacity);
    if (n_contacts == 0) return;
    const auto first = Kokkos::subview(ci, std::make_pair(0, n_contacts));
    using FirstView = decltype(first);
    ensure_extent(partner_id, "contact_partner_id", capacity);
    const auto partner = partner_id;
    Kokkos::parallel_for(
        "dustagg::partner_ids", Kokkos::RangePolicy<Space>(0, n_contacts), KOKKOS_LAMBDA(const int c) { partner(c) = id(cj(c)); });
    using Comparison = ThenById<FirstView, ViewOf<Space, int*>>;
    Kokkos::BinSort<FirstView, Comparison> sort(first, Comparison{Kokkos::BinOp1D<FirstView>(n, 0, std::max(n, 1)), partner_id},
                                                /*sort_within_bins=*/true);
    sort.create_permute_vector();
    const auto sorted = sort.get_permute_vector();
    const auto order = contact_from;
    Kokkos::parallel_for(
        "dustagg::contact_order", Kokkos::RangePolicy<Space>(0, n_contacts),
        KOKKOS_LAMBDA(const int c) { order(c) = static_cast<int>(sorted(c)); });
  }
};

}  // namespace dustagg::kernels
