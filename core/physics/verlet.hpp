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

// The formulas are templates on their scalar, as the contact formulas (portability.hpp): double for one
// particle, Lanes for a batch of particles in the host kernels' SIMD lanes, each lane rounding as one
// particle does. The later arguments take their scalar from the first (so Vec3::Zero() may be passed).
template <class T>
using Vector3Of = typename Eigen::Quaternion<T>::Vector3;

// Step 1: x_new = x + (v dt + F_old dt^2 / (2m)).
template <class T>
DUSTAGG_HD Vector3<T> predicted_position_m(const Vector3<T>& position_m, const Vector3Of<T>& velocity_m_s,
                                           const Vector3Of<T>& force_old_N, const VerletFactors& f) {
  return position_m + (velocity_m_s * f.dt_s + force_old_N * f.position_per_force_m_N);
}

// The product a b: for one particle Eigen's own (with SSE2 or NEON, in packets of two); for lanes the
// same operations in the same order, written out, so that a lane rounds as a particle does
// (Verlet.ABatchInLanesTurnsEachParticleAsItTurnsAlone checks it).
DUSTAGG_HD Quat quaternion_product(const Quat& a, const Quat& b) { return a * b; }
#if defined(DUSTAGG_HOST_LANES)
inline Eigen::Quaternion<Lanes> quaternion_product(const Eigen::Quaternion<Lanes>& a, const Eigen::Quaternion<Lanes>& b) {
  return Eigen::Quaternion<Lanes>((a.w() * b.w() - a.y() * b.y()) - (a.z() * b.z() + a.x() * b.x()),
                                  (a.w() * b.x() + a.y() * b.z()) - (a.z() * b.y() - a.x() * b.w()),
                                  (a.w() * b.y() + a.y() * b.w()) + (a.z() * b.x() - a.x() * b.z()),
                                  (a.w() * b.z() - a.y() * b.x()) + (a.z() * b.w() + a.x() * b.y()));
}
#endif

// cos h and sin h / |spin| in closed form where `large` is set (h = sqrt(h2)), for one particle or lane
// by lane: no SIMD sine or cosine rounds as the scalar ones do.
DUSTAGG_HD void closed_form_turn(double h2, double half_dt_s, bool large, double& cos_h, double& sin_h_per_spin_s) {
  if (!large) return;
  const double h = math::sqrt(h2);
  cos_h = math::cos(h);
  sin_h_per_spin_s = math::sin(h) * (half_dt_s / h);
}
#if defined(DUSTAGG_HOST_LANES)
inline void closed_form_turn(const Lanes& h2, double half_dt_s, const LaneMask& large, Lanes& cos_h, Lanes& sin_h_per_spin_s) {
  for (int l = 0; l < lane_count; ++l) {
    double c = cos_h[l], s = sin_h_per_spin_s[l];
    closed_form_turn(h2[l], half_dt_s, large[l], c, s);
    cos_h[l] = c, sin_h_per_spin_s[l] = s;
  }
}
#endif

// The exact rotation by the mean angular velocity of the step, omega + tau_old dt / (2I): second-order
// like the position update, and the quaternion stays a rotation (physics.md §10.5). It turns q by the
// unit quaternion (cos h, sin h spin/|spin|), h = |spin| dt / 2. A monomer's h is small (one of 0.6 um
// rolling at 15 m/s turns by 5e-3 rad in a step of the default 2e-10 s), so for h < 0.1 cos h and
// sin h / |spin| come from their Taylor series to h^8, exact to round-off there (the first term left
// out, h^10/10!, is below 3e-17): no sine, cosine or square root per particle. For h < 1e-4 (a resting
// or slowly rolling monomer: most of a cake) the series to h^2 is as exact: the terms left out, h^4/4!
// and h^4/5!, are below 5e-18, a twentieth of the round-off of 1, and it costs half the full series.
// Larger turns take the closed form. No spin (or a non-finite one) leaves q as it is. In lanes each
// form is computed where some lane needs it and each lane takes its own.
template <class T>
DUSTAGG_HD Eigen::Quaternion<T> rotated_orientation(const Eigen::Quaternion<T>& orientation, const Vector3Of<T>& angular_velocity_rad_s,
                                                    const Vector3Of<T>& torque_old_Nm, const VerletFactors& f) {
  const Vector3<T> spin = angular_velocity_rad_s + torque_old_Nm * f.spin_per_torque_rad_s_Nm;
  const double half_dt_s = 0.5 * f.dt_s;
  const T h2 = squared_norm(spin) * (half_dt_s * half_dt_s);
  const auto turns = h2 > 0.0;
  if (!any(turns)) return orientation;
  const auto tiny = h2 < 1e-8;
  T cos_h = 1.0 - 0.5 * h2;
  T sin_h_per_spin_s = half_dt_s * (1.0 - h2 * (1.0 / 6));
  if (!all(tiny)) {
    cos_h = select(tiny, cos_h, 1.0 + h2 * (-1.0 / 2 + h2 * (1.0 / 24 + h2 * (-1.0 / 720 + h2 * (1.0 / 40320)))));
    sin_h_per_spin_s = select(
        tiny, sin_h_per_spin_s,
        half_dt_s * (1.0 + h2 * (-1.0 / 6 + h2 * (1.0 / 120 + h2 * (-1.0 / 5040 + h2 * (1.0 / 362880))))));
    closed_form_turn(h2, half_dt_s, turns && !(h2 < 0.01), cos_h, sin_h_per_spin_s);
  }
  const Vector3<T> axis = spin * sin_h_per_spin_s;
  const Eigen::Quaternion<T> turned = quaternion_product(Eigen::Quaternion<T>(cos_h, axis.x(), axis.y(), axis.z()), orientation);
  // Renormalised (physics.md §3.2). A product of unit quaternions has |q|^2 = 1 + e with e of a few
  // roundings, and one Newton step for 1/|q| from 1, (3 - |q|^2) / 2, errs by 3e^2/8: round-off for
  // |e| < 1e-9, with no square root or division (they were 40 % of the predictor's time).
  const T norm2 = turned.w() * turned.w() + turned.x() * turned.x() + turned.y() * turned.y() + turned.z() * turned.z();
  const auto near_unit = math::fabs(norm2 - 1.0) < 1e-9;
  T scale = 0.5 * (3.0 - norm2);
  if (!all(near_unit)) scale = select(near_unit, scale, 1.0 / math::sqrt(norm2));
  return Eigen::Quaternion<T>(select(turns, turned.w() * scale, orientation.w()), select(turns, turned.x() * scale, orientation.x()),
                              select(turns, turned.y() * scale, orientation.y()), select(turns, turned.z() * scale, orientation.z()));
}

// Step 5: v += (F_old + F_new) dt / (2m); the same with torques and I for omega (per_load: the factor
// dt / (2m) or dt / (2I) of VerletFactors).
template <class T>
DUSTAGG_HD Vector3<T> corrected_velocity(const Vector3<T>& velocity, const Vector3Of<T>& load_old, const Vector3Of<T>& load_new,
                                         double per_load) {
  return velocity + (load_old + load_new) * per_load;
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
