// Step 3b of physics.md §5.1 and §2.4: the contact list. Every contact's geometry at the new positions;
// broken contacts book their losses and leave the list, which closes up, the survivors keeping their
// history; the new touching pairs of the neighbour search are appended in (i, j) order (each particle's
// slots of them: contact_slots.hpp).
#pragma once

#include "contact_arrays.hpp"
#include "contact_slots.hpp"
#include "energy_channels.hpp"
#include "lane_batch.hpp"
#include "neighbour_search.hpp"
#include "views.hpp"

#include "physics/contact_energies.hpp"

namespace dustagg::kernels {

// This evaluation's normal, distance and contact radius of every contact.
template <class Space>
struct ContactGeometry {
  ViewOf<Space, double* [3]> normal;
  ViewOf<Space, double*> distance, radius;
  // How many contacts the last measurement found stretched beyond breaking: left on the device, read
  // with the step's new touching pairs in one wait (NeighbourSearch::filter).
  ViewOf<Space, int> broken;
  // The largest compression of the contacts kept (those that do not break) at any measurement since
  // the engine was built or restored (0: none compressed), on the device: every contact an evaluation
  // takes is measured here, and a measurement raises it by an atomic max only where it exceeds it (after
  // the first steps, almost never), so a step neither waits for it nor launches a kernel for it.
  ViewOf<Space, double> peak_compression;
  // The contacts that broke at the last update, in order (their indices before it), listed in one pass
  // over the distances: their losses are booked, their slots dropped and the list closed up from them.
  ViewOf<Space, int*> broken_in_order;
  // The rows uncleared, as ContactArrays's: a contact is measured before its geometry is read.
  explicit ContactGeometry(int capacity = 0)
      : normal(uncleared<decltype(normal)>("contact_normal", capacity)),
        distance(uncleared<decltype(distance)>("contact_distance", capacity)),
        radius(uncleared<decltype(radius)>("contact_radius", capacity)),
        broken("broken_contacts"),
        peak_compression("peak_compression"),
        broken_in_order(uncleared<decltype(broken_in_order)>("contacts_broken_in_order", capacity)) {}
};

struct PairPhysics {
  ContactLaw law;  // the sphere-sphere law
  double radius_m, inertia_kg_m2, dt_s;
};

// The geometry of contact c (of i and j) into g; returns its compression.
template <class Rows, class Geometry>
KOKKOS_INLINE_FUNCTION double measure(const Rows& x, int i, int j, int c, const Geometry& g, const ContactLaw& law, double r) {
  const Vec3 separation = row(x, i) - row(x, j);
  const double d = separation.norm();
  set_row(g.normal, c, separation / d);
  g.distance(c) = d;
  g.radius(c) = jkr_contact_radius(law, 2.0 * r - d);
  return 2.0 * r - d;
}

// A measured contact's compression counted: as breaking, or as kept, into the largest kept (`most`,
// from 0: the peak is never below). Without branches: which way they go is data, and mispredicted they
// cost the geometry pass 13 %.
KOKKOS_INLINE_FUNCTION void count_breaking(const ContactLaw& law, double compression, int& breaking, double& most) {
  const bool breaks = jkr_contact_breaks(law, compression);
  breaking += breaks;
  const double kept = breaks ? 0.0 : compression;
  most = kept > most ? kept : most;
}

// The peak compression raised to `most` where that exceeds it (after the first steps, almost never).
template <class Peak>
KOKKOS_INLINE_FUNCTION void raise_peak(const Peak& peak, double most) {
  if (most > peak()) Kokkos::atomic_fetch_max(&peak(), most);
}

#if defined(DUSTAGG_HOST_LANES)
// How many contacts ahead the geometry pass prefetches partner positions: on a 5e4 BAM2 aggregate the
// whole process took 0.94 of its time without at 16, and 32 was a little faster than 16 and than 64; on
// a static 5e4 RBD cake 0.93 (docs/kernels.md).
inline constexpr int geometry_prefetch_distance = 32;

// measure() for a batch of contacts in lanes (the contact-radius solve stops lane by lane where the
// scalar one stops); returns how many of them are stretched beyond breaking, and raises `most` to the
// largest compression of the others.
template <class Rows, class Arrays, class Geometry>
__attribute__((flatten)) int measure_in_lanes(const Rows& x, const Arrays& a, int c0, int n_contacts, const Geometry& g,
                                              const ContactLaw& law, double r, double& most) {
  const LaneBatch batch{c0};
  // Partner j's position a few batches ahead: i walks through storage in order, j jumps about.
  for (int c = c0 + geometry_prefetch_distance; c < c0 + geometry_prefetch_distance + lane_count && c < n_contacts; ++c)
    kokkos_compat::prefetch(&x(a.cj(c), 0));
  const Vector3<Lanes> separation = batch.vector(x, [&](int c) { return a.ci(c); }) - batch.vector(x, [&](int c) { return a.cj(c); });
  const Lanes d = math::sqrt(squared_norm(separation));
  const Vector3<Lanes> unit = separation / d;
  const Lanes compression = 2.0 * r - d;
  const Lanes contact_radius = jkr_contact_radius(law, compression);
  set_row(g.normal, batch, unit), set_values(g.distance, batch, d), set_values(g.radius, batch, contact_radius);
  int broken = 0;
  for (int l = 0; l < lane_count; ++l) count_breaking(law, compression[l], broken, most);
  return broken;
}
#endif

// The host form of measure_contacts: batches of lane_count contacts in SIMD lanes, the last, incomplete
// one contact by contact.
template <class Space, class Fx>
void measure_contacts_in_lanes(const PairPhysics& s, int n_contacts, const ViewOf<Space, double* [3]>& x,
                               const ContactArrays<Space, Fx>& a, const ContactGeometry<Space>& g) {
#if defined(DUSTAGG_HOST_LANES)
  const ContactLaw law = s.law;
  const double r = s.radius_m;
  const int batches = (n_contacts + lane_count - 1) / lane_count;
  Kokkos::parallel_reduce(
      "dustagg::contact_geometry_in_lanes", Kokkos::RangePolicy<Space>(0, batches),
      [=](const int b, int& count) {
        const int c0 = b * lane_count;
        double most = 0.0;  // the peak is never below 0
        if (c0 + lane_count <= n_contacts) {
          count += measure_in_lanes(x, a, c0, n_contacts, g, law, r, most);
        } else {
          for (int c = c0; c < n_contacts; ++c) count_breaking(law, measure(x, a.ci(c), a.cj(c), c, g, law, r), count, most);
        }
        raise_peak(g.peak_compression, most);  // one look at the peak a batch
      },
      Kokkos::Sum<int, typename Space::memory_space>(g.broken));
#else
  (void)s, (void)n_contacts, (void)x, (void)a, (void)g;
#endif
}

// Every contact's geometry at the current positions, in a loop of its own: its short body lets a core
// overlap the chains of divisions and square roots (distance, normal, Newton iterations) of consecutive
// contacts, which the long force kernel cannot, and the force kernel then reads no partner positions.
// Counts the contacts stretched beyond breaking into g.broken, on the device, and raises the peak
// compression with the others.
template <class Space, class Fx>
void measure_contacts(const PairPhysics& s, int n_contacts, const ViewOf<Space, double* [3]>& x, const ContactArrays<Space, Fx>& a,
                      const ContactGeometry<Space>& g) {
  if (contacts_in_lanes<Space>()) return measure_contacts_in_lanes(s, n_contacts, x, a, g);
  const ContactLaw law = s.law;
  const double r = s.radius_m;
  Kokkos::parallel_reduce(
      "dustagg::contact_geometry", Kokkos::RangePolicy<Space>(0, n_contacts),
      KOKKOS_LAMBDA(const int c, int& count) {
        double most = 0.0;
        count_breaking(law, measure(x, a.ci(c), a.cj(c), c, g, law, r), count, most);
        raise_peak(g.peak_compression, most);
      },
      Kokkos::Sum<int, typename Space::memory_space>(g.broken));
}

// The losses of the contacts that break at this geometry (physics.md §2.4, contact_interaction.hpp), the
// first `n_broken` of g.broken_in_order (list_broken_contacts), booked into the ledger in contact order.
template <class Space, class Fx>
void book_broken_contacts(const PairPhysics& s, int n_broken, const ParticleViews<Space>& p, const ContactArrays<Space, Fx>& a,
                          const ContactGeometry<Space>& g, const DeviceLedger<Space>& ledger) {
  const ContactLaw law = s.law;
  const double r = s.radius_m, inertia = s.inertia_kg_m2, dt = s.dt_s;
  const TangentialSwitches fx{Fx::rolling, Fx::sliding, Fx::twisting};
  const auto q = p.q;
  const auto w = p.w, t_old = p.t_old;
  const double potential_at_break = contact_breaking_J(law);
  const auto broken = g.broken_in_order;
  ledger.sum(
      "dustagg::broken_contacts", 0, n_broken, p.group, KOKKOS_LAMBDA(const int listed, const EnergySum<Space>& sum) {
        const int c = broken(listed), i = a.ci(c), j = a.cj(c);
        const double compression = 2.0 * r - g.distance(c);  // as measured by measure_contacts
        const double damping_work_J = Fx::damping_history ? broken_damping_work_J(a.damping_old(c), compression, a.delta_old(c)) : 0.0;
        SpringEnergies springs;
        if (Fx::pointers || Fx::twisting) {
          TangentialHistory h = a.history(c);
          const SpinState spin{row(w, i), row(w, j), row(t_old, i), row(t_old, j)};
          const TangentialInteraction end = tangential_interaction(law, fx, r, inertia, dt, quat(q, i), quat(q, j), spin,
                                                                   row(a.normal_old, c), row(g.normal, c), g.distance(c), false, h);
          const SpringEnergies last{a.springs_old(c, 0), a.springs_old(c, 1), a.springs_old(c, 2)};
          springs = broken_spring_loss(last, end);
        }
        EnergyLedger lost;
        add_breaking_energies(lost, potential_at_break, damping_work_J, springs);
        sum.add(i, lost);
      });
  ledger.book(/*replaces_elastic=*/false);
}

// The JKR hysteresis of the contacts made this step, [begin, end) of the list (physics.md §2.4), booked
// into the ledger of each one's group.
template <class Space>
void book_made_contacts(double making_J, int begin, int end, const ViewOf<Space, int*>& ci, const ViewOf<Space, int*>& group,
                        const DeviceLedger<Space>& ledger) {
  ledger.sum("dustagg::made_contacts", begin, end, group, KOKKOS_LAMBDA(const int c, const EnergySum<Space>& sum) {
    EnergyLedger made;
    made.dissipated_contact_J = making_J;
    sum.add(ci(c), made);
  });
  ledger.book(/*replaces_elastic=*/false);
}

// The contacts stretched beyond breaking at this geometry, in order, into g.broken_in_order; returns
// how many.
template <class Space>
int list_broken_contacts(const PairPhysics& s, int n_contacts, const ContactGeometry<Space>& g) {
  const ContactLaw law = s.law;
  const double r = s.radius_m;
  int listed = 0;
  Kokkos::parallel_scan(
      "dustagg::list_broken_contacts", Kokkos::RangePolicy<Space>(0, n_contacts),
      KOKKOS_LAMBDA(const int c, int& position, const bool final) {
        if (!jkr_contact_breaks(law, 2.0 * r - g.distance(c))) return;
        if (final) g.broken_in_order(position) = c;
        ++position;
      },
      listed);
  return listed;
}

// The broken contacts (the first n_broken of g.broken_in_order) leave the list, which closes up: the
// survivors from kept = n_contacts - n_broken on move, in order, into the broken ones' places below kept,
// with their history, this step's geometry and their index in their particles' slots; no other contact
// moves. A step breaks a handful of a cake's thousands of contacts, and copying every survivor to keep
// their order cost as much as a third of the geometry pass; the order serves locality only (the gather
// adds by slot, in partner order), and the locality sort restores it. The slots must have dropped the
// broken ones first (drop_broken_slots). Returns kept.
template <class Space, class Fx>
int close_up_contacts(int n_contacts, int n_broken, const ContactArrays<Space, Fx>& a, const ContactGeometry<Space>& g,
                      const ContactSlots<Space>& slots) {
  const int kept = n_contacts - n_broken;
  const auto broken = g.broken_in_order;
  // The survivors past kept are as many as the broken places below it, and those places are all
  // below kept: the moves read only rows past kept and write only rows below it.
  Kokkos::parallel_scan(
      "dustagg::close_up_contacts", Kokkos::RangePolicy<Space>(kept, n_contacts),
      KOKKOS_LAMBDA(const int c, int& moved, const bool final) {
        if (is_listed(broken, n_broken, c)) return;
        if (final) {
          const int place = broken(moved);
          a.copy_to(c, a, place);
          set_row(g.normal, place, row(g.normal, c));
          g.distance(place) = g.distance(c), g.radius(place) = g.radius(c);
          renumber_slots(a, slots, place);
        }
        ++moved;
      });
  return kept;
}

// New contacts for the search's new touching pairs, appended after the first `base` in (i, j) order, with
// their geometry (raising the peak compression). initial: a loaded sample's contacts, at delta_old =
// delta (physics.md §10.6); else made in a step, from the true compression at the step's start and the
// damping rate counted from 0 (§4a).
template <class Space, class Fx>
void append_new_contacts(const PairPhysics& s, int n, int base, const ParticleViews<Space>& p, const NeighbourSearch<Space>& search,
                         const ContactArrays<Space, Fx>& a, const ContactGeometry<Space>& g, bool initial) {
  const ContactLaw law = s.law;
  const double r = s.radius_m;
  const auto x = p.x, x_old = p.x_old;
  const auto q = p.q;
  const auto count = search.new_pair_count;
  const auto partners = search.new_partners;
  Kokkos::parallel_scan(
      "dustagg::new_offsets", Kokkos::RangePolicy<Space>(0, n + 1),
      KOKKOS_LAMBDA(const int i, int& sum, const bool final) {
        const int here = i < n ? count(i) : 0;
        if (final) count(i) = sum;
        sum += here;
      });
  const auto peak = g.peak_compression;
  // One thread a new pair (a step makes a handful, of thousands of particles): pair k is particle i's,
  // for the i whose offsets count(i) <= k < count(i + 1), found by a binary search in the offsets.
  Kokkos::parallel_for(
      "dustagg::create_contacts", Kokkos::RangePolicy<Space>(0, search.n_new_pairs), KOKKOS_LAMBDA(const int k) {
        const int i = count_below(count, n + 1, k + 1) - 1;
        const int j = partners(i, k - count(i)), c = base + k;
        const double compression = measure(x, i, j, c, g, law, r);
        raise_peak(peak, compression);
        const Vec3 normal = row(g.normal, c);
        a.ci(c) = i, a.cj(c) = j;
        set_row(a.normal_old, c, normal);
        a.delta_old(c) = initial ? compression : 2.0 * r - (row(x_old, i) - row(x_old, j)).norm();
        a.is_new(c) = initial ? 0 : 1;
        a.store_history(c, new_contact_history(quat(q, i), quat(q, j), normal));
        if (Fx::damping_history) a.damping_old(c) = 0.0;
      });
}

}  // namespace dustagg::kernels
