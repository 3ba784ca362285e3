// Reductions read only when a caller asks (energies, the largest compression); largest_value also
// finds the most contacts on a particle when the contact slots are rebuilt.
#pragma once

#include "views.hpp"

namespace dustagg::kernels {

// Sum of 1/2 m |v|^2 over the n rows of v (m: the mass, or the moment of inertia for angular velocities).
template <class Space>
double kinetic_energy_J(int n, const ViewOf<Space, double* [3]>& v, double mass) {
  double sum = 0.0;
  Kokkos::parallel_reduce(
      "dustagg::kinetic_energy", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int p, double& total) { total += 0.5 * mass * (v(p, 0) * v(p, 0) + v(p, 1) * v(p, 1) + v(p, 2) * v(p, 2)); },
      sum);
  return sum;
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
