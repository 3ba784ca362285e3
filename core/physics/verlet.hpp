// Velocity Verlet (physics.md §5.1): the predictor, the exact rotation and the corrector of one
// particle, written once for both engines. The associations are the ones the bit-identity of the
// Kokkos host backends with the reference rests on: change them in this file only.
#pragma once

#include "portability.hpp"

namespace dustagg {

// The step's factors of the formulas below, the same for every particle: computed once, not four
// divisions a particle and step.
struct VerletFactors {
  double dt_s;
  double position_per_force_m_N;    // dt^2 / (2m)
  double velocity_per_force_m_s_N;  // dt / (2m)
  double spin_per_torque_rad_s_Nm;  // dt / (2I)
};

DUSTAGG_FORMULAS_BEGIN

DUSTAGG_HD VerletFactors verlet_factors(double dt_s, double mass_kg, double inertia_kg_m2) {
  return {dt_s, dt_s * dt_s / (2.0 * mass_kg), dt_s / (2.0 * mass_kg), dt_s / (2.0 * inertia_kg_m2)};
}

// Step 1: x_new = x + (v dt + F_old dt^2 / (2m)).
DUSTAGG_HD Vec3 predicted_position_m(const Vec3& position_m, const Vec3& velocity_m_s, const Vec3& force_old_N,
                                     const VerletFactors& f) {
  return position_m + (velocity_m_s * f.dt_s + force_old_N * f.position_per_force_m_N);
}

// The exact rotation by the mean angular velocity of the step, omega + tau_old dt / (2I): second-order
// like the position update, and the quaternion stays a rotation (physics.md §10.5). It turns q by the
// unit quaternion (cos h, sin h spin/|spin|), h = |spin| dt / 2. A monomer's h is small (one of 0.6 um
// rolling at 15 m/s turns by 5e-3 rad in a step of the default 2e-10 s), so for h < 0.1 cos h and
// sin h / |spin| come from their Taylor series to h^8, exact to round-off there (the first term left
// out, h^10/10!, is below 3e-17): no sine, cosine or square root per particle. For h < 1e-4 (a resting
// or slowly rolling monomer: most of a cake) the series to h^2 is as exact: the terms left out, h^4/4!
// and h^4/5!, are below 5e-18, a twentieth of the round-off of 1, and it costs half the full series.
// Larger turns take the closed form.
DUSTAGG_HD Quat rotated_orientation(const Quat& orientation, const Vec3& angular_velocity_rad_s, const Vec3& torque_old_Nm,
                                    const VerletFactors& f) {
  const Vec3 spin = angular_velocity_rad_s + torque_old_Nm * f.spin_per_torque_rad_s_Nm;
  const double half_dt_s = 0.5 * f.dt_s;
  const double h2 = spin.squaredNorm() * (half_dt_s * half_dt_s);
  if (!(h2 > 0.0)) return orientation;
  double cos_h, sin_h_per_spin_s;
  if (h2 < 1e-8) {
    cos_h = 1.0 - 0.5 * h2;
    sin_h_per_spin_s = half_dt_s * (1.0 - h2 * (1.0 / 6));
  } else if (h2 < 0.01) {
    cos_h = 1.0 + h2 * (-1.0 / 2 + h2 * (1.0 / 24 + h2 * (-1.0 / 720 + h2 * (1.0 / 40320))));
    sin_h_per_spin_s = half_dt_s * (1.0 + h2 * (-1.0 / 6 + h2 * (1.0 / 120 + h2 * (-1.0 / 5040 + h2 * (1.0 / 362880)))));
  } else {
    const double h = math::sqrt(h2);
    cos_h = math::cos(h);
    sin_h_per_spin_s = math::sin(h) * (half_dt_s / h);
  }
  const Vec3 axis = spin * sin_h_per_spin_s;
  Quat turned = Quat(cos_h, axis.x(), axis.y(), axis.z()) * orientation;
  // Renormalised (physics.md §3.2). A product of unit quaternions has |q|^2 = 1 + e with e of a few
  // roundings, and one Newton step for 1/|q| from 1, (3 - |q|^2) / 2, errs by 3e^2/8: round-off for
  // |e| < 1e-9, with no square root or division (they were 40 % of the predictor's time).
  const double norm2 = turned.squaredNorm();
  if (math::fabs(norm2 - 1.0) < 1e-9) turned.coeffs() *= 0.5 * (3.0 - norm2);
  else turned.normalize();
  return turned;
}

// Step 5: v += (F_old + F_new) dt / (2m); the same with torques and I for omega (per_load: the factor
// dt / (2m) or dt / (2I) of VerletFactors).
DUSTAGG_HD Vec3 corrected_velocity(const Vec3& velocity, const Vec3& load_old, const Vec3& load_new, double per_load) {
  return velocity + (load_old + load_new) * per_load;
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
