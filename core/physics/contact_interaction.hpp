// One contact's interaction for one step, assembled from the formulas of jkr.hpp, damping.hpp and
// tangential.hpp. Both the reference engine and the Kokkos kernels call these two functions, so they
// evaluate the same expressions in the same order. Effect switches are plain bools: kernels pass
// compile-time constants, which the compiler folds away with the code they guard.
#pragma once

#include "damping.hpp"
#include "jkr.hpp"
#include "tangential.hpp"

namespace dustagg {

template <class T>
struct NormalInteractionOf {
  T force_N;         // JKR + damping, positive = repulsive
  T damping_N;       // the damping part
  T damping_work_J;  // work of the damping force over the step (trapezoid with the previous one)
  T potential_J;     // JKR potential
};
using NormalInteraction = NormalInteractionOf<double>;

DUSTAGG_FORMULAS_BEGIN
// compression_old: delta at the previous evaluation (at creation: at the start of the step);
// rate_from_zero: a contact created in this step takes its damping rate from delta_old = 0 (§4a);
// a: the contact radius at `compression`, jkr_contact_radius(law, compression).
template <class T, class Mask>
DUSTAGG_HD NormalInteractionOf<T> normal_interaction_at(const ContactLaw& law, DampingModel damping_model, double dt_s,
                                                        const T& a, const T& compression, const T& compression_old,
                                                        const Mask& rate_from_zero, const T& damping_old_N) {
  const T v_delta = (compression - select(rate_from_zero, T(0.0), compression_old)) / dt_s;
  NormalInteractionOf<T> out;
  out.damping_N = normal_damping_force(damping_model, law, a, v_delta);
  // Work of the damping force over the step by the trapezoid rule, as velocity Verlet applies it.
  out.damping_work_J = 0.5 * (damping_old_N + out.damping_N) * (compression - compression_old);
  out.force_N = jkr_normal_force(law, a) + out.damping_N;
  out.potential_J = jkr_potential(law, a);
  return out;
}

// The same, solving for the contact radius itself.
DUSTAGG_HD NormalInteraction normal_interaction(const ContactLaw& law, DampingModel damping_model, double dt_s,
                                                double compression, double compression_old, bool rate_from_zero,
                                                double damping_old_N) {
  return normal_interaction_at(law, damping_model, dt_s, jkr_contact_radius(law, compression), compression,
                               compression_old, rate_from_zero, damping_old_N);
}
DUSTAGG_FORMULAS_END

struct TangentialSwitches {
  bool rolling, sliding, twisting;
};

// Energies of the three tangential springs of one contact.
template <class T>
struct SpringEnergiesOf {
  T rolling_J = 0.0, sliding_J = 0.0, twisting_J = 0.0;
};
using SpringEnergies = SpringEnergiesOf<double>;

template <class T>
struct TangentialInteractionOf {
  Vector3<T> force_i = Vector3<T>::Zero(), torque_i = Vector3<T>::Zero(), torque_j = Vector3<T>::Zero();
  SpringEnergiesOf<T> elastic, dissipated;
  bool pointers_moved = false;  // an inelastic correction rewrote the history's pointers
};
using TangentialInteraction = TangentialInteractionOf<double>;

// The per-contact history the tangential model updates.
struct TangentialHistory {
  Vec3 pointer_i_body, pointer_j_body;  // n1, n2 in the body frames of i and j
  double twist_rad;                     // phi
};

template <class T>
struct SpinStateOf {
  Vector3<T> omega_i, omega_j;            // at the start of the step
  Vector3<T> torque_i_old, torque_j_old;  // of the previous evaluation
};
using SpinState = SpinStateOf<double>;

// The contact pointers n1, n2 in the world frame and the displacements of the sliding and rolling
// springs they give (zero for a disabled spring).
template <class T>
struct SpringStretch {
  Vector3<T> n1, n2, xi_s = Vector3<T>::Zero(), xi_r = Vector3<T>::Zero();
};

DUSTAGG_FORMULAS_BEGIN
template <class T>
DUSTAGG_HD SpringStretch<T> spring_stretch(const ContactLaw& law, TangentialSwitches fx, double radius_m,
                                           const Vector3<T>& n1, const Vector3<T>& n2, const Vector3<T>& normal) {
  SpringStretch<T> s{n1, n2};
  if (fx.sliding) s.xi_s = sliding_displacement(radius_m, n1, n2, normal);
  if (fx.rolling) s.xi_r = rolling_displacement(law, n1, n2);
  return s;
}

// Whether the sliding or the rolling spring is stretched beyond its critical length, so that an
// inelastic correction is due (physics.md §3.5). A disabled spring has no displacement and never slips.
template <class T>
DUSTAGG_HD auto slips(const ContactLaw& law, const SpringStretch<T>& s) {
  return beyond_critical(s.xi_s, law.xi_slide_crit_m) || beyond_critical(s.xi_r, law.xi_roll_crit_m);
}

// Forces, torques and elastic energies of the springs at the pointers of `s` (already corrected), with
// the twist advanced and clamped; adds to `out`, whose dissipated sliding and rolling energies the
// corrections have set.
template <class T>
DUSTAGG_HD void add_spring_forces(const ContactLaw& law, TangentialSwitches fx, double radius_m, double inertia_kg_m2,
                                  double dt_s, const SpinStateOf<T>& spin, const Vector3<T>& normal_old,
                                  const Vector3<T>& normal, const T& distance_m, bool first_evaluation,
                                  const SpringStretch<T>& s, T& twist_rad, TangentialInteractionOf<T>& out) {
  if (fx.sliding) {
    const PairForceTorque<T> f = sliding_force_torques(law, radius_m, distance_m, s.n1, s.n2, normal);
    out.force_i = f.force_i;
    out.torque_i = f.torque_i;
    out.torque_j = f.torque_j;
    out.elastic.sliding_J = spring_energy(law.k_slide_N_m, squared_norm(s.xi_s));
  }
  if (fx.rolling) {
    const Vector3<T> t = rolling_torque(law, s.n1, s.n2);
    out.torque_i += t;
    out.torque_j -= t;
    out.elastic.rolling_J = spring_energy(law.k_roll_N_m, squared_norm(s.xi_r));
  }
  if (fx.twisting) {
    if (!first_evaluation) {
      twist_rad += twisting_increment(dt_s, inertia_kg_m2, spin.omega_i, spin.omega_j, spin.torque_i_old,
                                      spin.torque_j_old, normal_old, normal);
      out.dissipated.twisting_J = apply_inelastic_twisting(law, twist_rad);
    }
    const Vector3<T> t = twisting_torque(law, twist_rad, normal);
    out.torque_i += t;
    out.torque_j -= t;
    out.elastic.twisting_J = spring_energy(law.k_twist_Nm_rad, twist_rad * twist_rad);
  }
}

// Rolling, sliding and twisting at the current configuration (physics.md §3): inelastic corrections
// (sliding first, then rolling; twisting clamp), which update the history, then forces, torques and
// energies. The first evaluation of a run neither corrects nor advances the twist.
DUSTAGG_HD TangentialInteraction tangential_interaction(const ContactLaw& law, TangentialSwitches fx, double radius_m,
                                                        double inertia_kg_m2, double dt_s, const Quat& qi, const Quat& qj,
                                                        const SpinState& spin, const Vec3& normal_old,
                                                        const Vec3& normal, double distance_m, bool first_evaluation,
                                                        TangentialHistory& h) {
  TangentialInteraction out;
  // Each displacement is measured once; only an inelastic correction (rare) measures them again.
  SpringStretch<double> s =
      spring_stretch(law, fx, radius_m, rotate(qi, h.pointer_i_body), rotate(qj, h.pointer_j_body), normal);
  if (!first_evaluation && slips(law, s)) {
    if (fx.sliding && beyond_critical(s.xi_s, law.xi_slide_crit_m)) {
      out.dissipated.sliding_J = apply_inelastic_sliding(law, radius_m, s.n1, s.n2, normal);
      s = spring_stretch(law, fx, radius_m, s.n1, s.n2, normal);
    }
    if (fx.rolling && beyond_critical(s.xi_r, law.xi_roll_crit_m)) {
      out.dissipated.rolling_J = apply_inelastic_rolling(law, s.n1, s.n2);
      s = spring_stretch(law, fx, radius_m, s.n1, s.n2, normal);
    }
    out.pointers_moved = out.dissipated.sliding_J > 0.0 || out.dissipated.rolling_J > 0.0;
    if (out.pointers_moved) {
      h.pointer_i_body = rotate(qi.conjugate(), s.n1);
      h.pointer_j_body = rotate(qj.conjugate(), s.n2);
    }
  }
  add_spring_forces(law, fx, radius_m, inertia_kg_m2, dt_s, spin, normal_old, normal, distance_m, first_evaluation, s,
                    h.twist_rad, out);
  return out;
}

// What breaking a contact dissipates from its tangential springs (physics.md §2.4 with the trapezoid
// rule): their forces acted for half of the breaking step, so the loss is the mean of the spring
// energy at the last evaluation and at the end of the step, including what the inelastic limits
// would have removed by then (`at_end` is a tangential_interaction evaluated there on a copy).
DUSTAGG_HD SpringEnergies broken_spring_loss(const SpringEnergies& last, const TangentialInteraction& at_end) {
  return {0.5 * (last.rolling_J + at_end.elastic.rolling_J + at_end.dissipated.rolling_J),
          0.5 * (last.sliding_J + at_end.elastic.sliding_J + at_end.dissipated.sliding_J),
          0.5 * (last.twisting_J + at_end.elastic.twisting_J + at_end.dissipated.twisting_J)};
}

// Making and breaking a contact (physics.md §2.4), for monomer pairs and monomer-wall pairs in both
// engines. The JKR hysteresis: -U(a(0)) is booked when the surfaces touch and +U(a_break) when they
// part; either happens, on average, in mid-step, where the Verlet half-kick of the step supplies the work.
DUSTAGG_HD double contact_making_J(const ContactLaw& law) { return -jkr_potential(law, jkr_contact_radius(law, 0.0)); }
DUSTAGG_HD double contact_breaking_J(const ContactLaw& law) { return jkr_potential(law, law.a_break_m); }

// The damping force of the last evaluation also acted in the breaking step's half-kick: the trapezoid
// with zero over the compression change.
DUSTAGG_HD double broken_damping_work_J(double damping_force_old_N, double compression_m, double compression_old_m) {
  return 0.5 * damping_force_old_N * (compression_m - compression_old_m);
}

// A new contact's pointer for one particle: toward its partner (-n_c for i and +n_c for j of a pair, -n_w
// against a wall), stored in the particle's body frame.
DUSTAGG_HD Vec3 initial_pointer_body(const Quat& orientation, const Vec3& toward_partner) {
  return orientation.conjugate() * toward_partner;
}
// The history of a new pair contact of normal n_c (from j to i): initial pointers, no twist.
DUSTAGG_HD TangentialHistory new_contact_history(const Quat& qi, const Quat& qj, const Vec3& normal) {
  return {initial_pointer_body(qi, -normal), initial_pointer_body(qj, normal), 0.0};
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
