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
// like the position update, and the quaternion stays a rotation (physics.md §10.5).
DUSTAGG_HD Quat rotated_orientation(const Quat& orientation, const Vec3& angular_velocity_rad_s, const Vec3& torque_old_Nm,
                                    double dt_s, double inertia_kg_m2) {
  const Vec3 spin = angular_velocity_rad_s + torque_old_Nm * (dt_s / (2.0 * inertia_kg_m2));
  const double angle = spin.norm() * dt_s;
  if (!(angle > 0.0)) return orientation;
  Quat turned = Quat(Eigen::AngleAxisd(angle, spin.normalized())) * orientation;
  turned.normalize();
  return turned;
}

// Step 5: v += (F_old + F_new) dt / (2m); the same with torques and I for omega.
DUSTAGG_HD Vec3 corrected_velocity(const Vec3& velocity, const Vec3& load_old, const Vec3& load_new, double dt_s,
                                   double mass_or_inertia) {
  return velocity + (load_old + load_new) * (dt_s / (2.0 * mass_or_inertia));
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
