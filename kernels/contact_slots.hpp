// Per particle its contacts, in partner order, so that the gather adds contributions in the reference
// engine's order: rebuilt from the whole contact list after a storage reorder, a restore or a removal,
// and updated in place after a step's contact changes (a handful of particles' slots change; a rebuild
// reads every contact and sorts every particle's slots again).
#pragma once

#include <fmt/format.h>
#include <algorithm>
#include <cstdint>
#include <stdexcept>

#include "contact_arrays.hpp"
#include "counting_sort.hpp"
#include "diagnostics.hpp"
#include "host_copies.hpp"
#include "views.hpp"

namespace dustagg::kernels {

// Per particle its contacts, sorted by partner original id; beside each slot its partner's stored index,
// encoded -1 - index where the particle is the contact's second: the gather reads its role there, the
// neighbour search its known partners. `changed` (non-zero) flags the particles whose slots an update in
// place changed, or whose candidates a search around the movers changed, since their free candidates were
// last listed (NeighbourSearch::list_free lists theirs anew).
template <class Space>
struct ContactSlots {
  ViewOf<Space, int**> slot, partner;
  ViewOf<Space, int*> count, changed;
  // The slots uncleared (views.hpp): a particle's slots from its count on are never read.
  explicit ContactSlots(int n = 0)
      : slot(uncleared<decltype(slot)>("slot", n, slots_per_particle)),
        partner(uncleared<decltype(partner)>("slot_partner", n, slots_per_particle)),
        count("slot_count", n),
        changed("slots_changed", n) {}
};

// Contact c of particle k's partner, as a slot stores it.
template <class Arrays>
KOKKOS_INLINE_FUNCTION int slot_partner_of(const Arrays& a, int k, int c) {
  return a.ci(c) == k ? a.cj(c) : -1 - a.ci(c);
}

// Particle k's slots from `first_unordered` on inserted in partner original id (id) order among those
// before, which are in order; then every slot's partner.
template <class Arrays, class Slots, class Ids>
KOKKOS_INLINE_FUNCTION void order_slots(const Arrays& a, const Slots& s, const Ids& id, int k, int first_unordered) {
  const auto partner_id = [&](int c) { return id(a.ci(c) == k ? a.cj(c) : a.ci(c)); };
  const auto slot = [&](int u) -> int& { return s.slot(k, u); };
  const auto by_partner = [&](int c, int d) { return partner_id(c) < partner_id(d); };
  for (int u = first_unordered; u < s.count(k); ++u) insert_in_order(slot, 0, u, s.slot(k, u), by_partner);
  for (int u = 0; u < s.count(k); ++u) s.partner(k, u) = slot_partner_of(a, k, s.slot(k, u));
}

// Every particle's slots from the first n_contacts contacts. More contacts on a particle than
// `max_contacts` is a capacity error naming the lowest such particle, as the reference engine does.
template <class Space, class Fx>
void rebuild_slots(int n, int n_contacts, int max_contacts, const ContactArrays<Space, Fx>& a, const ContactSlots<Space>& slots,
                   const ViewOf<Space, int*>& id, std::int64_t step) {
  const auto slot = slots.slot;
  const auto slot_count = slots.count;
  Kokkos::deep_copy(slot_count, 0);
  Kokkos::parallel_for(
      "dustagg::slots", Kokkos::RangePolicy<Space>(0, n_contacts), KOKKOS_LAMBDA(const int c) {
        const int si = Kokkos::atomic_fetch_add(&slot_count(a.ci(c)), 1);
        if (si < slots_per_particle) slot(a.ci(c), si) = c;
        const int sj = Kokkos::atomic_fetch_add(&slot_count(a.cj(c)), 1);
        if (sj < slots_per_particle) slot(a.cj(c), sj) = c;
      });
  if (largest_value<Space, int>(n, slot_count) > max_contacts) {
    auto counts = host_copy(slot_count);
    auto ids = host_copy(id);
    int first = n;
    for (int k = 0; k < n; ++k)
      if (counts(k) > max_contacts) first = std::min(first, ids(k));
    throw std::runtime_error(
        fmt::format("contact capacity exceeded: particle {} has more than {} contacts at step {}", first, max_contacts, step));
  }
  Kokkos::parallel_for(
      "dustagg::sort_slots", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) { order_slots(a, slots, id, k, 1); });
}

// How many of the first `count` entries of the ascending `sorted` are below `value`.
template <class Sorted>
KOKKOS_INLINE_FUNCTION int count_below(const Sorted& sorted, int count, int value) {
  int low = 0, high = count;
  while (low < high) {
    const int middle = (low + high) / 2;
    if (sorted(middle) < value) low = middle + 1;
    else high = middle;
  }
  return low;
}

// Whether `value` is among the first `count` entries of the ascending `sorted`.
template <class Sorted>
KOKKOS_INLINE_FUNCTION bool is_listed(const Sorted& sorted, int count, int value) {
  const int below = count_below(sorted, count, value);
  return below < count && sorted(below) == value;
}

// The slots of the contacts that break dropped (broken: the first n_broken contact indices, ascending),
// before the list closes up (close_up_contacts): each particle that lost one is compacted by the one
// thread that claims it by flagging it changed (1). No particle is flagged before: the step's look for
// new pairs listed the flagged ones' free candidates again, which clears their flags.
template <class Space, class Fx>
void drop_broken_slots(int n_broken, const ViewOf<Space, int*>& broken, const ContactArrays<Space, Fx>& a, const ContactSlots<Space>& slots) {
  const auto slot = slots.slot, partner = slots.partner;
  const auto count = slots.count, changed = slots.changed;
  Kokkos::parallel_for(
      "dustagg::drop_broken_slots", Kokkos::RangePolicy<Space>(0, n_broken), KOKKOS_LAMBDA(const int listed) {
        for (int side = 0; side < 2; ++side) {
          const int k = side == 0 ? a.ci(broken(listed)) : a.cj(broken(listed));
          if (Kokkos::atomic_exchange(&changed(k), 1) != 0) continue;  // another of its broken contacts drops them
          int kept = 0;
          for (int u = 0; u < count(k); ++u) {
            if (is_listed(broken, n_broken, slot(k, u))) continue;
            slot(k, kept) = slot(k, u), partner(k, kept) = partner(k, u);
            ++kept;
          }
          count(k) = kept;
        }
      });
}

// Contact c, whose rows have just moved to index c, takes that index in its two particles' slots, each
// found by its partner there (their order, by partner id, stays). Only c's own two slots are written.
template <class Arrays, class Slots>
KOKKOS_INLINE_FUNCTION void renumber_slots(const Arrays& a, const Slots& s, int c) {
  for (int side = 0; side < 2; ++side) {
    const int k = side == 0 ? a.ci(c) : a.cj(c), partner = slot_partner_of(a, k, c);
    for (int u = 0; u < s.count(k); ++u)
      if (s.partner(k, u) == partner) s.slot(k, u) = c;
  }
}

// Contacts [begin, end) inserted into the slots of both their particles: appended by atomics, then each
// such particle's slots put in order by the one thread that claims it by flagging it changed (2; a
// particle that only lost contacts has 1), so that the work follows the new contacts, not the particles.
// Returns how many would give a particle more than max_contacts: the caller then rebuilds the slots,
// and the rebuild reports.
template <class Space, class Fx>
int insert_new_slots(int begin, int end, int max_contacts, const ContactArrays<Space, Fx>& a, const ContactSlots<Space>& slots,
                     const ViewOf<Space, int*>& id) {
  int overfull = 0;
  Kokkos::parallel_reduce(
      "dustagg::append_new_slots", Kokkos::RangePolicy<Space>(begin, end),
      KOKKOS_LAMBDA(const int c, int& too_many) {
        for (int side = 0; side < 2; ++side) {
          const int k = side == 0 ? a.ci(c) : a.cj(c), u = Kokkos::atomic_fetch_add(&slots.count(k), 1);
          if (u < max_contacts)
            slots.slot(k, u) = c;
          else
            ++too_many;
        }
      },
      overfull);
  if (overfull > 0) return overfull;
  Kokkos::parallel_for(
      "dustagg::order_new_slots", Kokkos::RangePolicy<Space>(begin, end), KOKKOS_LAMBDA(const int c) {
        for (int side = 0; side < 2; ++side) {
          const int k = side == 0 ? a.ci(c) : a.cj(c);
          if (Kokkos::atomic_exchange(&slots.changed(k), 2) != 2) order_slots(a, slots, id, k, 1);
        }
      });
  return 0;
}

}  // namespace dustagg::kernels
