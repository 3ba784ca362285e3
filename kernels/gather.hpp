// The gather: each particle sums its contacts' forces and torques in partner order (deterministic,
// no atomics), as the reference engine does. A slot's partner is >= 0 where the particle is the
// contact's first (contact_slots.hpp).
#pragma once

#include "contact_forces.hpp"
#include "contact_update.hpp"
#include "views.hpp"

namespace dustagg::kernels {

// Particle k's sums, written into f's and t's rows (the next step reads them as F_old, tau_old) and
// returned; the scalar corrector can take it as its loads (integration.hpp) where no pass adds to them
// after the gather (no walls), saving the pass and the reread of the sums. (The corrector in lanes would
// gather its four particles one after the other before its lanes start: slower than this pass.)
template <class Space>
struct GatheredLoads {
  ViewOf<Space, int**> slot, slot_partner;
  ViewOf<Space, int*> slot_count;
  ViewOf<Space, double* [3]> contact_force, torque_i, torque_j;
  ViewOf<Space, double* [3]> f, t;

  GatheredLoads(const ContactSlots<Space>& slots, const ContactLoads<Space>& loads, const ParticleViews<Space>& p)
      : slot(slots.slot), slot_partner(slots.partner), slot_count(slots.count), contact_force(loads.force),
        torque_i(loads.torque_i), torque_j(loads.torque_j), f(p.f), t(p.t) {}

  KOKKOS_INLINE_FUNCTION void operator()(const int k, Vec3& force_N, Vec3& torque_Nm) const {
    force_N = Vec3::Zero(), torque_Nm = Vec3::Zero();
    for (int s = 0; s < slot_count(k); ++s) {
      const int c = slot(k, s);
      if (slot_partner(k, s) >= 0) force_N += row(contact_force, c), torque_Nm += row(torque_i, c);
      else force_N -= row(contact_force, c), torque_Nm += row(torque_j, c);
    }
    set_row(f, k, force_N), set_row(t, k, torque_Nm);
  }

  // Particle k's sums into f's and t's rows alone: the gather as a pass.
  KOKKOS_INLINE_FUNCTION void operator()(const int k) const {
    Vec3 force_N, torque_Nm;
    (*this)(k, force_N, torque_Nm);
  }

  // Asks for particle k's loads as a contact's second particle (no-op on GPUs). Contacts are stored by
  // first particle, so those loads lie with its partners' and jump about in storage (on BAM2 70 % of the
  // gather's time waits for them), while its loads as the first come in order.
  KOKKOS_INLINE_FUNCTION void ask_for_second_roles(const int k) const {
    for (int s = 0; s < slot_count(k); ++s)
      if (slot_partner(k, s) < 0) {
        const int c = slot(k, s);
        kokkos_compat::prefetch(&contact_force(c, 0)), kokkos_compat::prefetch(&torque_j(c, 0));
      }
  }
};

// Whether the gather asks for the second roles' loads a few particles ahead: on host backends (a GPU
// hides the waits with other warps) where particles have four slots or more on average. BAM2 5e4 (six):
// the gather 0.58-0.60 -> 0.49-0.54 of the force kernel's time; with two (PCA, a cake) the look ahead
// costs more than the waits it saves (PCA 5e4: 0.54-0.57 -> 0.60-0.62, even looking only at particles
// with three slots or more).
template <class Space>
bool gather_looks_ahead(int n, int n_contacts) {
  return on_host<Space>() && n_contacts >= 2 * n;
}
// How far: four particles, about 24 slots on BAM2. Eight gave the same and sixteen a gather 2.5 % shorter
// (BAM2 5e4, kernel timer, three rounds each, 2026-12-25): half a percent of the step, not taken.
inline constexpr int gather_look_ahead_particles = 4;

// The gather as a pass of its own.
template <class Space>
void gather(int n, const GatheredLoads<Space>& loads, bool look_ahead) {
  const Kokkos::RangePolicy<Space> particles(0, n);
  if (!look_ahead) {
    Kokkos::parallel_for("dustagg::gather", particles, loads);
    return;
  }
  const int ahead = gather_look_ahead_particles;
  Kokkos::parallel_for(
      "dustagg::gather", particles, KOKKOS_LAMBDA(const int k) {
        if (k + ahead < n) loads.ask_for_second_roles(k + ahead);  // the last few have none ahead
        loads(k);
      });
}

}  // namespace dustagg::kernels
