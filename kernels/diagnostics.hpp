// Reductions read only when a caller asks (kinetic energies, the largest compression); largest_value also
// finds the most contacts on a particle when the contact slots are rebuilt.
#pragma once

#include "energy_channels.hpp"
#include "views.hpp"

namespace dustagg::kernels {

// Each group's kinetic energy, 1/2 m |v|^2 and 1/2 I |omega|^2 over its particles, in the ledger's sums.
template <class Space>
void sum_kinetic_energies(int n, const ParticleViews<Space>& p, double mass_kg, double inertia_kg_m2, const DeviceLedger<Space>& ledger) {
  const auto v = p.v, w = p.w;
  ledger.sum("dustagg::kinetic_energy", 0, n, p.group, KOKKOS_LAMBDA(const int k, const EnergySum<Space>& sum) {
    EnergyLedger e;
    e.kinetic_translational_J = 0.5 * mass_kg * (v(k, 0) * v(k, 0) + v(k, 1) * v(k, 1) + v(k, 2) * v(k, 2));
    e.kinetic_rotational_J = 0.5 * inertia_kg_m2 * (w(k, 0) * w(k, 0) + w(k, 1) * w(k, 1) + w(k, 2) * w(k, 2));
    sum.add(k, e);
  });
}

// The largest of the first n values (0 when n is 0).
template <class Space, class T>
T largest_value(int n, const ViewOf<Space, T*>& values) {
  if (n == 0) return T(0);
  T largest = T(0);
  Kokkos::parallel_reduce(
      "dustagg::largest_value", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int c, T& most) {
        if (values(c) > most) most = values(c);
      },
      Kokkos::Max<T>(largest));
  return largest;
}

}  // namespace dustagg::kernels
