// The locality sort: every `interval` steps the particles are stored along a Morton curve of their
// cells, and the contacts by their first particle, so that a kernel's neighbours sit close in memory
// (samples come in growth order). Storage order changes no result: a contact keeps its lower original id
// first and every particle sums its contacts in original-id order. Everything runs on the device; this
// file gives the orders, and the engine moves its rows by them (views.hpp's permute_rows).
#pragma once

#include <cstdint>

#include "counting_sort.hpp"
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

// The contacts' particle indices after the particles moved (old index -> to(old)).
template <class Space>
void renumber_contacts(int n_contacts, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& cj, const ViewOf<Space, int*>& to) {
  map_through<Space>(n_contacts, ci, to);
  map_through<Space>(n_contacts, cj, to);
}

template <class Space>
struct LocalitySort {
  static constexpr int interval = 50;
  // The rows are left as they stand while at most one neighbouring pair in this many is out of order:
  // a few rows out of place cost the passes next to nothing, and moving every row costs a few steps'
  // worth of passes (in an erosion launch of a 1e4 cake the projectiles and a few shaken monomers put 1
  // to 20 pairs out of order, and each such sort moved every particle and contact row).
  static constexpr int rows_per_tolerated_break = 64;
  static int tolerated_breaks(int rows) { return rows / rows_per_tolerated_break; }

  ViewOf<Space, int*> from, to;  // particle row k comes from row from(k); to is the inverse
  ViewOf<Space, int*> contact_from;  // contact row c comes from row contact_from(c)
  ViewOf<Space, std::uint64_t*> keys;
  ViewOf<Space, int*> partner_id;
  CountingSort<Space> particle_sort, contact_sort;

  // The order along the Morton curve of the cells of width `width_m`, ties by original id: it depends on
  // the keys and ids alone, not on the order the particles came in (a resumed run, whose engine starts
  // in the original order, then stores everything as the uninterrupted one does, and so sums its
  // energies in the same order). Returns false, with from and to left as they were, where at most
  // `tolerated` neighbouring pairs of particles stand out of that order (0: where they stand in it
  // already; a resting sample's particles keep their cells, and most of its sorts would move nothing).
  bool order_particles(int n, const ViewOf<Space, double* [3]>& x, const ViewOf<Space, int*>& id, double width_m, int tolerated) {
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
    const auto before = KOKKOS_LAMBDA(const int a, const int b) {
      return key_of(a) < key_of(b) || (key_of(a) == key_of(b) && id(a) < id(b));
    };
    if (out_of_order<Space>(n, before) <= tolerated) return false;
    // n bins over the keys' range (a monotone map, so bins follow the keys), then by key and id.
    const double bins_per_key = n / (static_cast<double>(largest_key) + 1.0);
    const int last_bin = n - 1;
    particle_sort.sort(n, n, n, KOKKOS_LAMBDA(const int k) {
      const int b = static_cast<int>(static_cast<double>(key_of(k)) * bins_per_key);
      return b < last_bin ? b : last_bin;
    });
    particle_sort.order_within_bins(n, before);
    ensure_extent(from, "particle_order", n), ensure_extent(to, "particle_inverse", n);
    const auto order_from = from, order_to = to;
    const auto sorted = particle_sort.order;  // new position -> old position
    Kokkos::parallel_for(
        "dustagg::particle_order", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) {
          order_from(k) = static_cast<int>(sorted(k));
          order_to(static_cast<int>(sorted(k))) = k;
        });
    return true;
  }

  // The contacts (first particle ci, second cj, both stored indices) by their first particle, ties by the
  // partner's original id; capacity: the contact arrays' extent. Returns false, with contact_from left as
  // it was, where at most `tolerated` neighbouring pairs of contacts stand out of that order (0: where they
  // stand in it already: no contact was made or moved since the last sort, and no particle moved).
  bool order_contacts(int n, int n_contacts, int capacity, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& cj,
                      const ViewOf<Space, int*>& id, int tolerated) {
    ensure_extent(contact_from, "contact_order", capacity);
    if (n_contacts == 0) return false;
    ensure_extent(partner_id, "contact_partner_id", capacity);
    const auto partner = partner_id;
    Kokkos::parallel_for(
        "dustagg::partner_ids", Kokkos::RangePolicy<Space>(0, n_contacts), KOKKOS_LAMBDA(const int c) { partner(c) = id(cj(c)); });
    const auto before = KOKKOS_LAMBDA(const int a, const int b) { return ci(a) < ci(b) || (ci(a) == ci(b) && partner(a) < partner(b)); };
    if (out_of_order<Space>(n_contacts, before) <= tolerated) return false;
    // One bin per first particle, then by the partner's id.
    contact_sort.sort(n_contacts, capacity, n, KOKKOS_LAMBDA(const int c) { return ci(c); });
    contact_sort.order_within_bins(n, KOKKOS_LAMBDA(const int a, const int b) { return partner(a) < partner(b); });
    const auto sorted = contact_sort.order;
    const auto order = contact_from;
    Kokkos::parallel_for(
        "dustagg::contact_order", Kokkos::RangePolicy<Space>(0, n_contacts),
        KOKKOS_LAMBDA(const int c) { order(c) = static_cast<int>(sorted(c)); });
    return true;
  }
};

}  // namespace dustagg::kernels
