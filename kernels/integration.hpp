// Steps 1, 2 and 5 of physics.md §5.1, particle-parallel: the predictor with the exact rotation, and the
// corrector with the check that the state is finite and the next step's prediction and skin check. The formulas
// are core/physics/verlet.hpp's.
#pragma once

#include "views.hpp"

#include "physics/verlet.hpp"

namespace dustagg::kernels {

// One particle's prediction: the position from x, v and the step's force, the orientation turned by
// omega and the step's torque, written into the next step's rows (x_next, q_next); returns the squared
// move (m^2) since the positions x_search. The predictor takes the old rows (x_old, F_old, tau_old) and
// the corrector its own step's (x, F, tau, with v and omega just corrected): one formula for both.
template <class Space>
struct Prediction {
  VerletFactors s;
  ViewOf<Space, double* [3]> x, v, w;
  ViewOf<Space, double* [4]> q;
  ViewOf<Space, double* [3]> x_next;
  ViewOf<Space, double* [4]> q_next;
  ViewOf<Space, double* [3]> x_search;

  KOKKOS_INLINE_FUNCTION double operator()(const int k, const Vec3& force_N, const Vec3& torque_Nm) const {
    const Vec3 moved = predicted_position_m(row(x, k), row(v, k), force_N, s);
    set_row(x_next, k, moved);
    set_quat(q_next, k, rotated_orientation(quat(q, k), row(w, k), torque_Nm, s));
    return (moved - row(x_search, k)).squaredNorm();
  }
};

// The step's force and torque on each particle as the force passes left them in f and t (the gather,
// the atomics, the walls). The corrector can also take gather.hpp's GatheredLoads, which sums them there.
template <class Space>
struct StoredLoads {
  ViewOf<Space, double* [3]> f, t;
  KOKKOS_INLINE_FUNCTION void operator()(const int k, Vec3& force_N, Vec3& torque_Nm) const {
    force_N = row(f, k), torque_Nm = row(t, k);
  }
};

// Every particle's prediction from the old rows (x_old, f_old, t_old) into x and q_next (the caller then
// exchanges q and q_next), where no corrector made it: the first step, and those after a restore or a
// removal. Returns the largest squared move since x_search (the skin check; a NaN there forces a new
// search, and the corrector stops the run on it in any case).
template <class Space>
double predict(const VerletFactors& s, int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search) {
  const Prediction<Space> particle{s, p.x_old, p.v, p.w, p.q, p.x, p.q_next, x_search};
  const auto f_old = p.f_old, t_old = p.t_old;
  double largest = 0.0;
  Kokkos::parallel_reduce(
      "dustagg::predict", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, double& most) {
        const double d2 = particle(k, row(f_old, k), row(t_old, k));
        if (!(d2 <= most)) most = d2;
      },
      Kokkos::Max<double>(largest));
  return largest;
}

// What the corrector tells the host: the lowest stored index of a particle whose position or velocity
// is not finite (n: none), and the largest squared move since x_search of the next step's prediction,
// so that the next step need not wait for it.
struct Corrected {
  int first_non_finite;
  double next_move2;
};

// v and omega from the old and new forces and torques (loads(k, force, torque): StoredLoads, or the
// gather's sums where no pass adds to them after it), and the next step's prediction made in the same
// pass (its x_old, v and F_old are this step's x, v and F): positions into x_old's rows, which this step
// no longer reads and the next step takes as its x, orientations into q_next. One pass over the
// particles a step instead of two; the same formulas and operands, so the same bits.
template <class Space, class Loads>
Corrected correct(const VerletFactors& s, int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search,
                  const Loads& loads) {
  const auto x = p.x, v = p.v, w = p.w, f_old = p.f_old, t_old = p.t_old;
  const Prediction<Space> next{s, x, v, w, p.q, p.x_old, p.q_next, x_search};
  Corrected out{n, 0.0};
  Kokkos::parallel_reduce(
      "dustagg::correct", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, int& lowest, double& most) {
        Vec3 force_N, torque_Nm;
        loads(k, force_N, torque_Nm);
        const Vec3 velocity = corrected_velocity(row(v, k), row(f_old, k), force_N, s.velocity_per_force_m_s_N);
        set_row(v, k, velocity);
        set_row(w, k, corrected_velocity(row(w, k), row(t_old, k), torque_Nm, s.spin_per_torque_rad_s_Nm));
        bool finite = true;
        for (int d = 0; d < 3; ++d) finite = finite && kokkos_math::isfinite(x(k, d)) && kokkos_math::isfinite(velocity[d]);
        if (!finite && k < lowest) lowest = k;
        const double d2 = next(k, force_N, torque_Nm);
        if (!(d2 <= most)) most = d2;
      },
      Kokkos::Min<int>(out.first_non_finite), Kokkos::Max<double>(out.next_move2));
  return out;
}

}  // namespace dustagg::kernels
