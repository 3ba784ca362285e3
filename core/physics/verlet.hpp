// Velocity Verlet (physics.md §5.1): the predictor, the exact rotation and the corrector of one
// particle, written once for both engines. The associations are the ones the bit-identity of the
// Kokkos host backends with the reference rests on: change them in this file only.
#pragma once

#include "portability.hpp"

namespace dustagg {
DUSTAGG_FORMULAS_BEGIN

// Step 1: x_new = x + (v dt + F_old dt^2 / (2m)).
DUSTAGG_HD Vec3 predicted_position_m(const Vec3& position_m, const Vec3& velocity_m_s, const Vec3& force_old_N, double dt_s,
                                     double mass_kg) {
  return position_m + (velocity_m_s * dt_s + force_old_N * (dt_s * dt_s / (2.0 * mass_kg)));
}

// The exact rotation by the mean angular velocity of the step, omega + tau_old dt / (2I): second-order
// like the position update, and the quaternion stays a rotation (physics.md §10.5). It turns q by the
// unit quaternion (cos h, sin h spin/|spin|), h = |spin| dt / 2. A monomer's h is small (one of 0.6 um
// rolling at 15 m/s turns by 5e-3 rad in a step of the default 2e-10 s), so for h < 0.1 cos h and
// sin h / |spin| come from their Taylor series to h^8, exact to round-off there (the first term left
// out, h^10/10!, is below 3e-17): no sine, cosine or square root per particle. Larger turns take the
// closed form.
DUSTAGG_HD Quat rotated_orientation(const Quat& orientation, const Vec3& angular_velocity_rad_s, const Vec3& torque_old_Nm,
                                    double dt_s, double inertia_kg_m2) {
  const Vec3 spin = angular_velocity_rad_s + torque_old_Nm * (dt_s / (2.0 * inertia_kg_m2));
  const double half_dt_s = 0.5 * dt_s;
  const double h2 = spin.squaredNorm() * (half_dt_s * half_dt_s);
  if (!(h2 > 0.0)) return orientation;
  double cos_h, sin_h_per_spin_s;
  if (h2 < 0.01) {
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

// Step 5: v += (F_old + F_new) dt / (2m); the same with torques and I for omega.
DUSTAGG_HD Vec3 corrected_velocity(const Vec3& velocity, const Vec3& load_old, const Vec3& load_new, double dt_s,
                                   double mass_or_inertia) {
  return velocity + (load_old + load_new) * (dt_s / (2.0 * mass_or_inertia));
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
