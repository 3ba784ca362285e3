// Removing particles for good (Engine::remove_particles: an erosion launch freezing a fragment or ending
// a member), on the device: which stored rows and contacts stay, in their order. The engine then copies
// the kept rows into storage of the new size and renumbers the contacts and the original ids.
#pragma once

#include "views.hpp"

namespace dustagg::kernels {

// The rows whose particle stays (new_id(id(k)) >= 0; new_id: the new original index, -1 when removed), in
// storage order: kept row m comes from row from(m), and to(k) is row k's new row (-1 when removed).
// Returns how many stay.
template <class Space>
int order_kept_rows(int n, const ViewOf<Space, int*>& id, const ViewOf<Space, int*>& new_id, const ViewOf<Space, int*>& from,
                    const ViewOf<Space, int*>& to) {
  int kept = 0;
  Kokkos::parallel_scan(
      "dustagg::kept_rows", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, int& position, const bool final) {
        const bool stays = new_id(id(k)) >= 0;
        if (final) {
          to(k) = stays ? position : -1;
          if (stays) from(position) = k;
        }
        if (stays) ++position;
      },
      kept);
  return kept;
}

// The contacts that join a staying row to a removed one (to: order_kept_rows').
template <class Space>
int count_cut_contacts(int n_contacts, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& cj, const ViewOf<Space, int*>& to) {
  int cut = 0;
  Kokkos::parallel_reduce(
      "dustagg::cut_contacts", Kokkos::RangePolicy<Space>(0, n_contacts),
      KOKKOS_LAMBDA(const int c, int& sum) { sum += (to(ci(c)) < 0) != (to(cj(c)) < 0); }, cut);
  return cut;
}

// The contacts between staying rows, in their order: contact m comes from contact from(m). Returns how
// many (with no cut contact, a contact stays when its first particle does).
template <class Space>
int order_kept_contacts(int n_contacts, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& to, const ViewOf<Space, int*>& from) {
  int kept = 0;
  Kokkos::parallel_scan(
      "dustagg::kept_contacts", Kokkos::RangePolicy<Space>(0, n_contacts),
      KOKKOS_LAMBDA(const int c, int& position, const bool final) {
        if (to(ci(c)) < 0) return;
        if (final) from(position) = c;
        ++position;
      },
      kept);
  return kept;
}

}  // namespace dustagg::kernels
