// The gather: each particle sums its contacts' forces and torques in partner order (deterministic,
// no atomics), as the reference engine does. A slot's partner is >= 0 where the particle is the
// contact's first (contact_update.hpp's rebuild_slots).
#pragma once

#include "contact_forces.hpp"
#include "contact_update.hpp"
#include "views.hpp"

namespace dustagg::kernels {

template <class Space>
void gather(int n, const ContactSlots<Space>& slots, const ContactLoads<Space>& loads, const ParticleViews<Space>& p) {
  const auto slot = slots.slot, slot_partner = slots.partner;
  const auto slot_count = slots.count;
  const auto contact_force = loads.force, torque_i = loads.torque_i, torque_j = loads.torque_j;
  const auto f = p.f, t = p.t;
  Kokkos::parallel_for(
      "dustagg::gather", Kokkos::RangePolicy<Space>(0, n), KOKKOS_LAMBDA(const int k) {
        Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
        for (int s = 0; s < slot_count(k); ++s) {
          const int c = slot(k, s);
          if (slot_partner(k, s) >= 0) force += row(contact_force, c), torque += row(torque_i, c);
          else force -= row(contact_force, c), torque += row(torque_j, c);
        }
        set_row(f, k, force), set_row(t, k, torque);
      });
}

}  // namespace dustagg::kernels
