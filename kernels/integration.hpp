// Steps 1, 2 and 5 of physics.md §5.1, particle-parallel: the predictor with the exact rotation, and the
// corrector with the check that the state is finite. The formulas are core/physics/verlet.hpp's.
#pragma once

#include "views.hpp"

#include "physics/verlet.hpp"

namespace dustagg::kernels {

struct Integrator {
  double dt_s, mass_kg, inertia_kg_m2;
};

// x from x_old, v and the old force; q turned by omega and the old torque. Returns the largest squared
// move (m^2) since the positions x_search (the skin check; a NaN there forces a new search, and the
// corrector stops the run on it in any case).
template <class Space>
double predict(const Integrator& s, int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search) {
  const auto x = p.x, x_old = p.x_old, v = p.v, w = p.w, f_old = p.f_old, t_old = p.t_old;
  const auto q = p.q;
  double largest = 0.0;
  Kokkos::parallel_reduce(
      "dustagg::predict", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, double& most) {
        const Vec3 moved = predicted_position_m(row(x_old, k), row(v, k), row(f_old, k), s.dt_s, s.mass_kg);
        set_row(x, k, moved);
        const double d2 = (moved - row(x_search, k)).squaredNorm();
        if (!(d2 <= most)) most = d2;
        set_quat(q, k, rotated_orientation(quat(q, k), row(w, k), row(t_old, k), s.dt_s, s.inertia_kg_m2));
      },
      Kokkos::Max<double>(largest));
  return largest;
}

// v and omega from the old and new forces and torques. Returns the lowest stored index of a particle
// whose position or velocity is not finite (n: none).
template <class Space>
int correct(const Integrator& s, int n, const ParticleViews<Space>& p) {
  const auto x = p.x, v = p.v, w = p.w, f = p.f, t = p.t, f_old = p.f_old, t_old = p.t_old;
  int first_bad = n;
  Kokkos::parallel_reduce(
      "dustagg::correct", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, int& lowest) {
        set_row(v, k, corrected_velocity(row(v, k), row(f_old, k), row(f, k), s.dt_s, s.mass_kg));
        set_row(w, k, corrected_velocity(row(w, k), row(t_old, k), row(t, k), s.dt_s, s.inertia_kg_m2));
        bool finite = true;
        for (int d = 0; d < 3; ++d) finite = finite && kokkos_math::isfinite(x(k, d)) && kokkos_math::isfinite(v(k, d));
        if (!finite && k < lowest) lowest = k;
      },
      Kokkos::Min<int>(first_bad));
  return first_bad;
}

}  // namespace dustagg::kernels
