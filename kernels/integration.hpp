// Steps 1, 2 and 5 of physics.md §5.1, particle-parallel: the predictor with the exact rotation, and the
// corrector with the check that the state is finite and the next predictor's skin check. The formulas
// are core/physics/verlet.hpp's.
#pragma once

#include "views.hpp"

#include "physics/verlet.hpp"

namespace dustagg::kernels {

struct Integrator {
  double dt_s, mass_kg, inertia_kg_m2;
};

// One particle's prediction: x from x_old, v and the old force, q turned by omega and the old torque;
// returns its squared move (m^2) since the positions x_search.
template <class Space>
struct PredictParticle {
  Integrator s;
  ParticleViews<Space> p;
  ViewOf<Space, double* [3]> x_search;

  KOKKOS_INLINE_FUNCTION double operator()(const int k) const {
    const Vec3 moved = predicted_position_m(row(p.x_old, k), row(p.v, k), row(p.f_old, k), s.dt_s, s.mass_kg);
    set_row(p.x, k, moved);
    set_quat(p.q, k, rotated_orientation(quat(p.q, k), row(p.w, k), row(p.t_old, k), s.dt_s, s.inertia_kg_m2));
    return (moved - row(x_search, k)).squaredNorm();
  }
};

// Every particle's prediction. With measure_move, returns the largest squared move since x_search (the
// skin check; a NaN there forces a new search, and the corrector stops the run on it in any case).
// Without it (the last step's corrector measured that move already: Corrected::next_move2) the pass
// reduces nothing, so a device step does not wait for it, and returns 0.
template <class Space>
double predict(const Integrator& s, int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search,
               bool measure_move) {
  const PredictParticle<Space> particle{s, p, x_search};
  const Kokkos::RangePolicy<Space> all(0, n);
  if (!measure_move) {
    Kokkos::parallel_for("dustagg::predict", all, KOKKOS_LAMBDA(const int k) { particle(k); });
    return 0.0;
  }
  double largest = 0.0;
  Kokkos::parallel_reduce(
      "dustagg::predict", all,
      KOKKOS_LAMBDA(const int k, double& most) {
        const double d2 = particle(k);
        if (!(d2 <= most)) most = d2;
      },
      Kokkos::Max<double>(largest));
  return largest;
}

// What the corrector tells the host: the lowest stored index of a particle whose position or velocity
// is not finite (n: none), and the largest squared move since x_search that the next step's predictor
// will make (its x_old, v and F_old are this step's x, v and F), so that the next step need not wait for it.
struct Corrected {
  int first_non_finite;
  double next_move2;
};

// v and omega from the old and new forces and torques.
template <class Space>
Corrected correct(const Integrator& s, int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search) {
  const auto x = p.x, v = p.v, w = p.w, f = p.f, t = p.t, f_old = p.f_old, t_old = p.t_old;
  Corrected out{n, 0.0};
  Kokkos::parallel_reduce(
      "dustagg::correct", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, int& lowest, double& most) {
        const Vec3 velocity = corrected_velocity(row(v, k), row(f_old, k), row(f, k), s.dt_s, s.mass_kg);
        set_row(v, k, velocity);
        set_row(w, k, corrected_velocity(row(w, k), row(t_old, k), row(t, k), s.dt_s, s.inertia_kg_m2));
        bool finite = true;
        for (int d = 0; d < 3; ++d) finite = finite && kokkos_math::isfinite(x(k, d)) && kokkos_math::isfinite(velocity[d]);
        if (!finite && k < lowest) lowest = k;
        const double d2 = (predicted_position_m(row(x, k), velocity, row(f, k), s.dt_s, s.mass_kg) - row(x_search, k)).squaredNorm();
        if (!(d2 <= most)) most = d2;
      },
      Kokkos::Min<int>(out.first_non_finite), Kokkos::Max<double>(out.next_move2));
  return out;
}

}  // namespace dustagg::kernels
