// Steps 1, 2 and 5 of physics.md §5.1, particle-parallel: the predictor with the exact rotation, and the
// corrector with the check that the state is finite and the next step's prediction and skin check. The formulas
// are core/physics/verlet.hpp's.
#pragma once

#include <type_traits>

#include "lane_batch.hpp"
#include "views.hpp"

#include "physics/verlet.hpp"

namespace dustagg::kernels {

// One particle's prediction (k an index), or a batch's in SIMD lanes (k a LaneBatch, host backends): the
// position from x, v and the step's force, the orientation turned by omega and the step's torque,
// written into the next step's rows (x_next, q_next); returns the squared move (m^2) since the positions
// x_search. The predictor takes the old rows (x_old, F_old, tau_old) and the corrector its own step's
// (x, F, tau, with v and omega just corrected): one formula for both.
template <class Space>
struct Prediction {
  VerletFactors s;
  ViewOf<Space, double* [3]> x, v, w;
  ViewOf<Space, double* [4]> q;
  ViewOf<Space, double* [3]> x_next;
  ViewOf<Space, double* [4]> q_next;
  ViewOf<Space, double* [3]> x_search;

  template <class Index, class T>
  KOKKOS_INLINE_FUNCTION T operator()(const Index& k, const Vector3<T>& force_N, const Vector3<T>& torque_Nm) const {
    const Vector3<T> moved = predicted_position_m(row(x, k), row(v, k), force_N, s);
    set_row(x_next, k, moved);
    set_quat(q_next, k, rotated_orientation(quat(q, k), row(w, k), torque_Nm, s));
    return squared_norm(moved - row(x_search, k));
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
#if defined(DUSTAGG_HOST_LANES)
  void operator()(const LaneBatch& b, Vector3<Lanes>& force_N, Vector3<Lanes>& torque_Nm) const {
    force_N = row(f, b), torque_Nm = row(t, b);
  }
#endif
};

// The largest squared move, in particle order: a NaN stays the largest unless a later move replaces it,
// as a NaN move forces a search either way.
KOKKOS_INLINE_FUNCTION void raise_move(double d2, double& most) {
  if (!(d2 <= most)) most = d2;
}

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
        raise_move(particle(k, row(f_old, k), row(t_old, k)), most);
      },
      Kokkos::Max<double>(largest));
  return largest;
}

// What the corrector tells the host: the lowest stored index of a particle whose position or velocity
// is not finite (n or more: none; a Min reducer starts from the largest int), and the largest squared
// move since x_search of the next step's prediction, so that the next step need not wait for it; and
// whether it also measured the largest move of each block of rows (correct_in_lanes).
struct Corrected {
  int first_non_finite;
  double next_move2;
  bool moves_by_block = false;
};

// The corrector in lanes measures the moves per block of this many consecutive rows (a multiple of
// lane_count, so that its batches are those of a pass over single batches): the look for new touching
// pairs bounds a particle's partners' moves by their blocks' (neighbour_search.hpp). Storage follows a
// Morton curve, so a block is a compact piece of the sample, and 64 rows keep 93 % of a cake's particles
// with all their free candidates in their own block (the 1e5 erosion launch).
inline constexpr int rows_per_move_block = 64;
KOKKOS_INLINE_FUNCTION int move_blocks(int n) { return (n + rows_per_move_block - 1) / rows_per_move_block; }

// One particle's correction, or a batch's in lanes, and the next step's prediction made in the same pass
// (its x_old, v and F_old are this step's x, v and F): v and omega from the old and new forces and
// torques (loads(k, force, torque): StoredLoads, or the gather's sums where no pass adds to them after
// it), positions into x_old's rows, which this step no longer reads and the next step takes as its x,
// orientations into q_next. One pass over the particles a step instead of two; the same formulas and
// operands, so the same bits. Lowers `lowest` to a particle whose position or velocity is not finite;
// returns the squared move of the next prediction.
template <class Space, class Loads>
struct Correction {
  VerletFactors s;
  ViewOf<Space, double* [3]> x, v, w, f_old, t_old;
  Loads loads;
  Prediction<Space> next;

  KOKKOS_INLINE_FUNCTION double operator()(const int k, int& lowest) const {
    Vec3 force_N, torque_Nm;
    loads(k, force_N, torque_Nm);
    return corrected(k, force_N, torque_Nm, lowest);
  }
#if defined(DUSTAGG_HOST_LANES)
  // Everything inlined (flatten), as in the contact kernels: the lanes then stay in registers.
  __attribute__((flatten)) Lanes operator()(const LaneBatch& b, int& lowest) const {
    Vector3<Lanes> force_N, torque_Nm;
    loads(b, force_N, torque_Nm);
    return corrected(b, force_N, torque_Nm, lowest);
  }
#endif

 private:
  KOKKOS_INLINE_FUNCTION void check_finite(const int k, const Vec3& velocity, int& lowest) const {
    bool finite = true;
    for (int d = 0; d < 3; ++d) finite = finite && kokkos_math::isfinite(x(k, d)) && kokkos_math::isfinite(velocity[d]);
    if (!finite && k < lowest) lowest = k;
  }
#if defined(DUSTAGG_HOST_LANES)
  void check_finite(const LaneBatch& b, const Vector3<Lanes>& velocity, int& lowest) const {
    for (int l = 0; l < lane_count; ++l) check_finite(b.c0 + l, Vec3(velocity[0][l], velocity[1][l], velocity[2][l]), lowest);
  }
#endif

  template <class Index, class T>
  KOKKOS_INLINE_FUNCTION T corrected(const Index& k, const Vector3<T>& force_N, const Vector3<T>& torque_Nm, int& lowest) const {
    const Vector3<T> velocity = corrected_velocity(row(v, k), row(f_old, k), force_N, s.velocity_per_force_m_s_N);
    set_row(v, k, velocity);
    set_row(w, k, corrected_velocity(row(w, k), row(t_old, k), torque_Nm, s.spin_per_torque_rad_s_Nm));
    check_finite(k, velocity, lowest);
    return next(k, force_N, torque_Nm);
  }
};

// The host form of correct where particles go in lanes (lane_batch.hpp): batches of lane_count particles
// in SIMD lanes, the last, incomplete one particle by particle, a block of rows_per_move_block rows at a
// time, whose largest move (m, the root of the largest squared one) goes into block_move_m.
#if defined(DUSTAGG_HOST_LANES)
static_assert(rows_per_move_block % lane_count == 0, "a block of rows holds whole batches of lanes");
#endif
template <class Space, class Loads>
Corrected correct_in_lanes(int n, const Correction<Space, Loads>& particle, const ViewOf<Space, double*>& block_move_m) {
  Corrected out{n, 0.0, true};
#if defined(DUSTAGG_HOST_LANES)
  Kokkos::parallel_reduce(
      "dustagg::correct_in_lanes", Kokkos::RangePolicy<Space>(0, move_blocks(n)),
      [=](const int block, int& lowest, double& most) {
        const int begin = block * rows_per_move_block, end = begin + rows_per_move_block < n ? begin + rows_per_move_block : n;
        double block_most = 0.0;
        int k = begin;
        for (; k + lane_count <= end; k += lane_count) {
          const Lanes d2 = particle(LaneBatch{k}, lowest);
          for (int l = 0; l < lane_count; ++l) raise_move(d2[l], block_most);
        }
        for (; k < end; ++k) raise_move(particle(k, lowest), block_most);
        block_move_m(block) = kokkos_math::sqrt(block_most);
        raise_move(block_most, most);
      },
      Kokkos::Min<int>(out.first_non_finite), Kokkos::Max<double>(out.next_move2));
#else
  (void)particle, (void)block_move_m;
#endif
  return out;
}

// The step's correction of the particles p, with the next prediction into x_old and q_next.
template <class Space, class Loads>
Correction<Space, Loads> correction_of(const VerletFactors& s, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search,
                                       const Loads& loads) {
  return {s, p.x, p.v, p.w, p.f_old, p.t_old, loads, Prediction<Space>{s, p.x, p.v, p.w, p.q, p.x_old, p.q_next, x_search}};
}

// Every particle's correction and next prediction (Correction); in lanes also each block's largest move
// into block_move_m (move_blocks(n) rows).
template <class Space, class Loads>
Corrected correct(const VerletFactors& s, int n, const ParticleViews<Space>& p, const ViewOf<Space, double* [3]>& x_search,
                  const Loads& loads, const ViewOf<Space, double*>& block_move_m) {
  const Correction<Space, Loads> particle = correction_of(s, p, x_search, loads);
  // The corrector in lanes takes the loads as stored (the gather's pass): gathering its four particles one
  // after the other before the lanes start is slower than the pass (bench/README.md).
  if constexpr (std::is_same<Loads, StoredLoads<Space>>::value)
    if (particles_in_lanes<Space>()) return correct_in_lanes(n, particle, block_move_m);
  Corrected out{n, 0.0};
  Kokkos::parallel_reduce(
      "dustagg::correct", Kokkos::RangePolicy<Space>(0, n),
      KOKKOS_LAMBDA(const int k, int& lowest, double& most) { raise_move(particle(k, lowest), most); },
      Kokkos::Min<int>(out.first_non_finite), Kokkos::Max<double>(out.next_move2));
  return out;
}

}  // namespace dustagg::kernels
