// One contact's interaction for one step, assembled from the formulas of jkr.hpp, damping.hpp and
// tangential.hpp. Both the reference engine and the Kokkos kernels call these two functions, so they
// evaluate the same expressions in the same order. Effect switches are plain bools: kernels pass
// compile-time constants, which the compiler folds away with the code they guard.
#pragma once

#include "damping.hpp"
#include "jkr.hpp"
#include "tangential.hpp"

namespace dustagg {

struct NormalInteraction {
  double force_N;         // JKR + damping, positive = repulsive
  double damping_N;       // the damping part
  double damping_work_J;  // work of the damping force over the step (trapezoid with the previous one)
  double potential_J;     // JKR potential
};

// compression_old: delta at the previous evaluation (at creation: at the start of the step);
// rate_from_zero: a contact created in this step takes its damping rate from delta_old = 0 (§4a);
// a: the contact radius at `compression`, jkr_contact_radius(law, compression).
DUSTAGG_HD NormalInteraction normal_interaction_at(const ContactLaw& law, DampingModel damping_model, double dt_s,
                                                   double a, double compression, double compression_old,
                                                   bool rate_from_zero, double damping_old_N) {
  const double v_delta = (compression - (rate_from_zero ? 0.0 : compression_old)) / dt_s;
  NormalInteraction out;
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

struct TangentialSwitches {
  bool rolling, sliding, twisting;
};

// Energies of the three tangential springs of one contact.
struct SpringEnergies {
  double rolling_J = 0.0, sliding_J = 0.0, twisting_J = 0.0;
};

struct TangentialInteraction {
  Vec3 force_i = Vec3::Zero(), torque_i = Vec3::Zero(), torque_j = Vec3::Zero();
  SpringEnergies elastic, dissipated;
  bool pointers_moved = false;  // an inelastic correction rewrote the history's pointers
};

// The per-contact history the tangential model updates.
struct TangentialHistory {
  Vec3 pointer_i_body, pointer_j_body;  // n1, n2 in the body frames of i and j
  double twist_rad;                     // phi
};

struct SpinState {
  Vec3 omega_i, omega_j;            // at the start of the step
  Vec3 torque_i_old, torque_j_old;  // of the previous evaluation
};

// Rolling, sliding and twisting at the current configuration (physics.md §3): inelastic corrections
// (sliding first, then rolling; twisting clamp), which update the history, then forces, torques and
// energies. The first evaluation of a run neither corrects nor advances the twist.
DUSTAGG_HD TangentialInteraction tangential_interaction(const ContactLaw& law, TangentialSwitches fx, double radius_m,
                                                        double inertia_kg_m2, double dt_s, const Quat& qi, const Quat& qj,
                                                        const SpinState& spin, const Vec3& normal_old,
                                                        const Vec3& normal, double distance_m, bool first_evaluation,
                                                        TangentialHistory& h) {
  TangentialInteraction out;
  Vec3 n1 = rotate(qi, h.pointer_i_body), n2 = rotate(qj, h.pointer_j_body);
  // Each displacement is measured once; only an inelastic correction (rare) measures them again.
  Vec3 xi_s = Vec3::Zero(), xi_r = Vec3::Zero();
  const auto measure = [&] {
    if (fx.sliding) xi_s = sliding_displacement(radius_m, n1, n2, normal);
    if (fx.rolling) xi_r = rolling_displacement(law, n1, n2);
  };
  measure();
  if (!first_evaluation) {
    if (fx.sliding && beyond_critical(xi_s, law.xi_slide_crit_m)) {
      out.dissipated.sliding_J = apply_inelastic_sliding(law, radius_m, n1, n2, normal);
      measure();
    }
    if (fx.rolling && beyond_critical(xi_r, law.xi_roll_crit_m)) {
      out.dissipated.rolling_J = apply_inelastic_rolling(law, n1, n2);
      measure();
    }
    out.pointers_moved = out.dissipated.sliding_J > 0.0 || out.dissipated.rolling_J > 0.0;
    if (out.pointers_moved) {
      h.pointer_i_body = rotate(qi.conjugate(), n1);
      h.pointer_j_body = rotate(qj.conjugate(), n2);
    }
  }
  if (fx.sliding) {
    const PairForceTorque s = sliding_force_torques(law, radius_m, distance_m, n1, n2, normal);
    out.force_i = s.force_i;
    out.torque_i = s.torque_i;
    out.torque_j = s.torque_j;
    out.elastic.sliding_J = spring_energy(law.k_slide_N_m, xi_s.squaredNorm());
  }
  if (fx.rolling) {
    const Vec3 t = rolling_torque(law, n1, n2);
    out.torque_i += t;
    out.torque_j -= t;
    out.elastic.rolling_J = spring_energy(law.k_roll_N_m, xi_r.squaredNorm());
  }
  if (fx.twisting) {
    if (!first_evaluation) {
      h.twist_rad += twisting_increment(dt_s, inertia_kg_m2, spin.omega_i, spin.omega_j, spin.torque_i_old,
                                        spin.torque_j_old, normal_old, normal);
      out.dissipated.twisting_J = apply_inelastic_twisting(law, h.twist_rad);
    }
    const Vec3 t = twisting_torque(law, h.twist_rad, normal);
    out.torque_i += t;
    out.torque_j -= t;
    out.elastic.twisting_J = spring_energy(law.k_twist_Nm_rad, h.twist_rad * h.twist_rad);
  }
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

}  // namespace dustagg
