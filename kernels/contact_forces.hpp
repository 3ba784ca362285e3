// Step 4 of physics.md §5.1: every contact's force and torques, contact-parallel, with one JKR solve per
// contact (the geometry comes from contact_update.hpp's measure_contacts). The results are stored per
// contact for the gather (deterministic), or added to the particles with atomics; the energy channels
// are reduced in the same pass.
#pragma once

#include "contact_arrays.hpp"
#include "contact_update.hpp"
#include "energy_channels.hpp"
#include "lane_batch.hpp"
#include "views.hpp"

#include "physics/contact_energies.hpp"

namespace dustagg::kernels {

// One contact's energy channels at this evaluation.
KOKKOS_INLINE_FUNCTION EnergyLedger contact_energies(double potential_J, double damping_work_J, const SpringEnergies& elastic,
                                                    const SpringEnergies& dissipated) {
  EnergyLedger e;
  add_evaluation_energies(e, potential_J, damping_work_J, elastic, dissipated);
  return e;
}

// Each contact's force on its first particle and the torques on both, for the gather.
template <class Space>
struct ContactLoads {
  ViewOf<Space, double* [3]> force, torque_i, torque_j;
  // The rows uncleared, as ContactArrays's: a contact's loads are evaluated before the gather reads them.
  explicit ContactLoads(int capacity = 0)
      : force(uncleared<decltype(force)>("contact_force", capacity)),
        torque_i(uncleared<decltype(torque_i)>("contact_torque_i", capacity)),
        torque_j(uncleared<decltype(torque_j)>("contact_torque_j", capacity)) {}
};

// What the force kernel reads and writes. contact_force evaluates one contact on any backend;
// contact_forces_in_lanes (host compilers) evaluates a batch in SIMD lanes with the same formulas.
template <class Space, class Fx>
struct ForceKernel {
  ContactArrays<Space, Fx> a;
  ViewOf<Space, double* [4]> q;
  ViewOf<Space, double* [3]> w, t_old, f, t;
  ViewOf<Space, int*> group;  // each particle's, for the energy sums of several groups
  ContactLoads<Space> loads;
  ContactGeometry<Space> g;
  ContactLaw law;
  double r, dt, inertia;
  bool first_evaluation, atomics;
  int n_contacts;
};

// How far ahead the force kernel prefetches partner rows on host backends: 16 contacts (about five
// particles) measured best on a 5e4 BAM2 aggregate, 16.2 -> 14.5 ms (4 and 8: 15 ms).
inline constexpr int prefetch_distance = 16;

template <class Kernel>
KOKKOS_INLINE_FUNCTION void prefetch_partner(const Kernel& k, int c) {
  // Partner j's rows, a few contacts ahead: j jumps about in storage, i walks through it in order.
  if (c + prefetch_distance < k.n_contacts) {
    const int ahead = k.a.cj(c + prefetch_distance);
    kokkos_compat::prefetch(&k.q(ahead, 0)), kokkos_compat::prefetch(&k.w(ahead, 0));
    kokkos_compat::prefetch(&k.t_old(ahead, 0));
  }
}

// The history a contact keeps from this evaluation for the next one.
template <class Fx, class Arrays>
KOKKOS_INLINE_FUNCTION void keep_evaluation(const Arrays& a, int c, const Vec3& normal, double compression, double damping_N) {
  set_row(a.normal_old, c, normal);
  a.delta_old(c) = compression;
  if (a.is_new(c)) a.is_new(c) = 0;
  if (Fx::damping_history) a.damping_old(c) = damping_N;
}

#if defined(DUSTAGG_HOST_LANES)
// The same for a batch of contacts in lanes.
template <class Fx, class Arrays>
void keep_evaluation(const Arrays& a, const LaneBatch& b, const Vector3<Lanes>& normal, const Lanes& compression, const Lanes& damping_N) {
  set_row(a.normal_old, b, normal);
  set_values(a.delta_old, b, compression);
  for (int c = b.c0; c < b.c0 + lane_count; ++c)
    if (a.is_new(c)) a.is_new(c) = 0;
  if constexpr (Fx::damping_history) set_values(a.damping_old, b, damping_N);
}
#endif

template <class Space, class Fx>
KOKKOS_INLINE_FUNCTION void contact_force(const ForceKernel<Space, Fx>& k, int c, const EnergySum<Space>& sum) {
  prefetch_partner(k, c);
  const ContactArrays<Space, Fx>& a = k.a;
  const int i = a.ci(c), j = a.cj(c);
  const double distance = k.g.distance(c);
  const Vec3 normal = row(k.g.normal, c);
  const double compression = 2.0 * k.r - distance;
  const double damping_old = Fx::damping_history ? a.damping_old(c) : 0.0;
  const NormalInteraction nrm = normal_interaction_at(k.law, Fx::damping, k.dt, k.g.radius(c), compression, a.delta_old(c),
                                                      a.is_new(c) != 0, damping_old);
  Vec3 force = nrm.force_N * normal, torque_i = Vec3::Zero(), torque_j = Vec3::Zero();
  SpringEnergies elastic, dissipated;
  if (Fx::pointers || Fx::twisting) {
    TangentialHistory h = a.history(c);
    const SpinState spin{row(k.w, i), row(k.w, j), row(k.t_old, i), row(k.t_old, j)};
    const TangentialInteraction t =
        tangential_interaction(k.law, TangentialSwitches{Fx::rolling, Fx::sliding, Fx::twisting}, k.r, k.inertia, k.dt, quat(k.q, i),
                               quat(k.q, j), spin, row(a.normal_old, c), normal, distance, k.first_evaluation, h);
    // Only what changed is written back: the pointers move only in an inelastic correction.
    if (t.pointers_moved) a.store_pointers(c, h);
    if (Fx::twisting) a.twist(c) = h.twist_rad;
    force += t.force_i, torque_i = t.torque_i, torque_j = t.torque_j;
    elastic = t.elastic, dissipated = t.dissipated;
    a.springs_old(c, 0) = elastic.rolling_J, a.springs_old(c, 1) = elastic.sliding_J, a.springs_old(c, 2) = elastic.twisting_J;
  }
  if (k.atomics) {
    for (int d = 0; d < 3; ++d) {
      Kokkos::atomic_add(&k.f(i, d), force[d]), Kokkos::atomic_add(&k.f(j, d), -force[d]);
      Kokkos::atomic_add(&k.t(i, d), torque_i[d]), Kokkos::atomic_add(&k.t(j, d), torque_j[d]);
    }
  } else {
    set_row(k.loads.force, c, force), set_row(k.loads.torque_i, c, torque_i), set_row(k.loads.torque_j, c, torque_j);
  }
  sum.add(i, contact_energies(nrm.potential_J, nrm.damping_work_J, elastic, dissipated));
  keep_evaluation<Fx>(a, c, normal, compression, nrm.damping_N);
}

#if defined(DUSTAGG_HOST_LANES)
// Contacts c0 ... c0 + lane_count - 1 in the lanes of one register, with stored forces (no atomics) and
// after the first evaluation. Each lane computes what contact_force computes, to the bit, and the
// energies are added lane by lane in contact order, as contact_force adds them. Returns false, having
// written nothing, when a spring of the batch slips: the inelastic corrections run per contact.
// Everything it calls is inlined (flatten): the lanes then stay in registers instead of passing through
// the stack between the helpers (forces of a 5e4 BAM2 aggregate 10.5 -> 9.4 ms on one core).
template <class Space, class Fx>
__attribute__((flatten)) bool contact_forces_in_lanes(const ForceKernel<Space, Fx>& k, int c0, const EnergySum<Space>& sum) {
  const ContactArrays<Space, Fx>& a = k.a;
  const LaneBatch batch{c0};
  const auto first = [&](int c) { return a.ci(c); };
  const auto second = [&](int c) { return a.cj(c); };
  const TangentialSwitches fx{Fx::rolling, Fx::sliding, Fx::twisting};
  for (int l = 0; l < lane_count; ++l) prefetch_partner(k, c0 + l);
  const Vector3<Lanes> normal = row(k.g.normal, batch);
  const Lanes distance = values(k.g.distance, batch);
  TangentialInteractionOf<Lanes> tan;
  Lanes twist(0.0);
  if constexpr (Fx::pointers || Fx::twisting) {
    SpringStretch<Lanes> stretch{Vector3<Lanes>::Zero(), Vector3<Lanes>::Zero()};
    if constexpr (Fx::pointers) {
      stretch = spring_stretch(k.law, fx, k.r, rotate(batch.quaternion(k.q, first), row(a.b1, batch)),
                               rotate(batch.quaternion(k.q, second), row(a.b2, batch)), normal);
      if (any(slips(k.law, stretch))) return false;
    }
    if constexpr (Fx::twisting) twist = values(a.twist, batch);
    const SpinStateOf<Lanes> spin{batch.vector(k.w, first), batch.vector(k.w, second), batch.vector(k.t_old, first),
                                  batch.vector(k.t_old, second)};
    add_spring_forces(k.law, fx, k.r, k.inertia, k.dt, spin, row(a.normal_old, batch), normal, distance, false, stretch,
                      twist, tan);
  }
  const Lanes compression = 2.0 * k.r - distance;
  const Lanes damping_old = Fx::damping_history ? values(a.damping_old, batch) : Lanes(0.0);
  const LaneMask is_new = batch.lanes([&](int c) { return a.is_new(c); }) != 0.0;
  const NormalInteractionOf<Lanes> nrm =
      normal_interaction_at(k.law, Fx::damping, k.dt, values(k.g.radius, batch), compression, values(a.delta_old, batch), is_new,
                            damping_old);
  const Vector3<Lanes> force = nrm.force_N * normal + tan.force_i;
  set_row(k.loads.force, batch, force), set_row(k.loads.torque_i, batch, tan.torque_i), set_row(k.loads.torque_j, batch, tan.torque_j);
  if constexpr (Fx::twisting) set_values(a.twist, batch, twist);
  if constexpr (Fx::pointers || Fx::twisting)
    set_row(a.springs_old, batch, Vector3<Lanes>(tan.elastic.rolling_J, tan.elastic.sliding_J, tan.elastic.twisting_J));
  keep_evaluation<Fx>(a, batch, normal, compression, nrm.damping_N);
  sum.add_in_order(
      lane_count, [&](int l) { return a.ci(c0 + l); },
      [&](int l) {
        return contact_energies(nrm.potential_J[l], nrm.damping_work_J[l],
                                {tan.elastic.rolling_J[l], tan.elastic.sliding_J[l], tan.elastic.twisting_J[l]},
                                {tan.dissipated.rolling_J[l], tan.dissipated.sliding_J[l], tan.dissipated.twisting_J[l]});
      });
  return true;
}
#endif

// The host force kernel: batches of lane_count contacts, each in SIMD lanes unless it is the last,
// incomplete one or a spring in it slips (then contact by contact).
template <class Space, class Fx>
void contact_forces_by_batch(const ForceKernel<Space, Fx>& k, const DeviceLedger<Space>& ledger) {
#if defined(DUSTAGG_HOST_LANES)
  const int batches = (k.n_contacts + lane_count - 1) / lane_count;
  ledger.sum("dustagg::contact_forces_in_lanes", 0, batches, k.group, [=](const int b, const EnergySum<Space>& sum) {
    const int c0 = b * lane_count, c_end = c0 + lane_count < k.n_contacts ? c0 + lane_count : k.n_contacts;
    if (c_end - c0 == lane_count && contact_forces_in_lanes(k, c0, sum)) return;
    for (int c = c0; c < c_end; ++c) contact_force(k, c, sum);
  });
#else
  (void)k, (void)ledger;
#endif
}

// Every contact's force and torques; this evaluation's energy channels replace the ledger's elastic ones
// and add to its dissipated ones.
template <class Space, class Fx>
void contact_forces(const ForceKernel<Space, Fx>& k, const DeviceLedger<Space>& ledger) {
  if (contacts_in_lanes<Space>() && !k.atomics && !k.first_evaluation) {
    contact_forces_by_batch(k, ledger);
  } else {
    ledger.sum("dustagg::contact_forces", 0, k.n_contacts, k.group,
               KOKKOS_LAMBDA(const int c, const EnergySum<Space>& sum) { contact_force(k, c, sum); });
  }
  ledger.book(/*replaces_elastic=*/true);
}

}  // namespace dustagg::kernels
