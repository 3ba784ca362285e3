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
};

// The gather as a pass of its own.
template <class Space>
void gather(int n, const GatheredLoads<Space>& loads) {
  Kokkos::parallel_for(
      "dustagg::gather", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) {
        Vec3 force_N, torque_Nm;
        loads(k, force_N, torque_Nm);
      });
}

}  // namespace dustagg::kernels
