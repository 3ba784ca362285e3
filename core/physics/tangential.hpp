// Rolling, sliding and twisting between two monomers (physics.md §3; Wada et al. 2007).
//
// n1 is particle i's contact pointer (towards j), n2 particle j's (towards i), both unit vectors;
// nc = (x_i - x_j)/d is the contact normal. Forces and torques are the exact derivatives of
// U_r = k_r |xi_r|^2 / 2, U_s = k_s |xi_s|^2 / 2 and U_t = k_t phi^2 / 2, so the pair exerts no net
// force or moment (momentum and angular momentum are conserved to round-off).
#pragma once

#include "contact_law.hpp"
#include "portability.hpp"

namespace dustagg {

DUSTAGG_FORMULAS_BEGIN
// Rolling displacement xi_r = R (n1 + n2)  (physics.md §3.3).
template <class T>
DUSTAGG_HD Vector3<T> rolling_displacement(const ContactLaw& law, const Vector3<T>& n1, const Vector3<T>& n2) {
  return law.reduced_radius_m * (n1 + n2);
}

// The part of dn = n1 - n2 perpendicular to the contact normal.
template <class T>
DUSTAGG_HD Vector3<T> pointer_difference_perp(const Vector3<T>& n1, const Vector3<T>& n2, const Vector3<T>& nc) {
  const Vector3<T> dn = n1 - n2;
  return dn - dot(dn, nc) * nc;
}

// Sliding displacement xi_s = r [dn - (dn . nc) nc]  (physics.md §3.3).
template <class T>
DUSTAGG_HD Vector3<T> sliding_displacement(double radius_m, const Vector3<T>& n1, const Vector3<T>& n2,
                                          const Vector3<T>& nc) {
  return radius_m * pointer_difference_perp(n1, n2, nc);
}

// Factor that makes a shift of a unit pointer n by -alpha c survive the renormalisation with the
// intended component along c: alpha = 1 / (1 - (n.c)^2 / |c|^2)  (physics.md §3.5).
DUSTAGG_HD double pointer_shift_factor(const Vec3& n, const Vec3& c) {
  const double c2 = squared_norm(c);
  const double denominator = 1.0 - math::square(dot(n, c)) / c2;
  return denominator > 1e-12 ? 1.0 / denominator : 1.0;
}

// Whether a spring displacement exceeds its critical length (compared squared: no root needed).
template <class T>
DUSTAGG_HD auto beyond_critical(const Vector3<T>& xi, double critical_m) {
  return squared_norm(xi) > critical_m * critical_m;
}

// Energy that the inelastic clamp of a spring of stiffness k removes when it brings a displacement
// of length |xi_before| back to |xi_after|: the saturated force k |xi_after| works over the excess
// (physics.md §3.5: k xi_crit (|xi| - xi_crit) per event).
template <class T>
DUSTAGG_HD T clamp_dissipation(double stiffness, const T& length_before, double length_after) {
  return stiffness * length_after * (length_before - length_after);
}

// Inelastic sliding (physics.md §3.5): if |xi_s| > xi_s,crit, shift both pointers so that the
// sliding displacement returns to its critical length. Returns the energy dissipated (0 if elastic).
DUSTAGG_HD double apply_inelastic_sliding(const ContactLaw& law, double radius_m, Vec3& n1, Vec3& n2,
                                          const Vec3& nc) {
  const Vec3 xi = sliding_displacement(radius_m, n1, n2, nc);
  if (!beyond_critical(xi, law.xi_slide_crit_m)) return 0.0;
  const double length = math::sqrt(squared_norm(xi));
  const Vec3 excess = (1.0 - law.xi_slide_crit_m / length) * xi;
  const double alpha1 = pointer_shift_factor(n1, excess);
  const double alpha2 = pointer_shift_factor(n2, excess);
  n1 = normalized(n1 - alpha1 * excess / (2.0 * radius_m));
  n2 = normalized(n2 + alpha2 * excess / (2.0 * radius_m));
  const double length_after = math::sqrt(squared_norm(sliding_displacement(radius_m, n1, n2, nc)));
  return clamp_dissipation(law.k_slide_N_m, length, length_after);
}

// Inelastic rolling (physics.md §3.5), on the sliding-corrected pointers: the excess of xi_r over
// xi_crit is split equally between the two pointers (c / r = c / (2R) each). Returns the dissipation.
DUSTAGG_HD double apply_inelastic_rolling(const ContactLaw& law, Vec3& n1, Vec3& n2) {
  const Vec3 xi = rolling_displacement(law, n1, n2);
  if (!beyond_critical(xi, law.xi_roll_crit_m)) return 0.0;
  const double length = math::sqrt(squared_norm(xi));
  const Vec3 excess = (1.0 - law.xi_roll_crit_m / length) * xi;
  const double alpha1 = pointer_shift_factor(n1, excess);
  const double alpha2 = pointer_shift_factor(n2, excess);
  const double pair_radius = 2.0 * law.reduced_radius_m;
  n1 = normalized(n1 - alpha1 * excess / pair_radius);
  n2 = normalized(n2 - alpha2 * excess / pair_radius);
  const double length_after = math::sqrt(squared_norm(rolling_displacement(law, n1, n2)));
  return clamp_dissipation(law.k_roll_N_m, length, length_after);
}
DUSTAGG_FORMULAS_END

template <class T>
struct PairForceTorque {
  Vector3<T> force_i;  // on i; j receives -force_i
  Vector3<T> torque_i;
  Vector3<T> torque_j;
};

DUSTAGG_FORMULAS_BEGIN
// Sliding: F_i = (k_s r^2 / d)(dn . nc) dn_perp, tau_i = -k_s r^2 (n1 x dn_perp),
// tau_j = +k_s r^2 (n2 x dn_perp)  (physics.md §3.4).
template <class T>
DUSTAGG_HD PairForceTorque<T> sliding_force_torques(const ContactLaw& law, double radius_m, const T& distance_m,
                                                    const Vector3<T>& n1, const Vector3<T>& n2, const Vector3<T>& nc) {
  const Vector3<T> dn = n1 - n2;
  const T dn_along = dot(dn, nc);
  const Vector3<T> dn_perp = dn - dn_along * nc;
  const double k_r2 = law.k_slide_N_m * radius_m * radius_m;
  PairForceTorque<T> out;
  out.force_i = (k_r2 / distance_m) * dn_along * dn_perp;
  out.torque_i = -k_r2 * n1.cross(dn_perp);
  out.torque_j = k_r2 * n2.cross(dn_perp);
  return out;
}

// Rolling torque on i, tau_i = -k_r R^2 (n1 x n2); j receives -tau_i  (physics.md §3.4).
template <class T>
DUSTAGG_HD Vector3<T> rolling_torque(const ContactLaw& law, const Vector3<T>& n1, const Vector3<T>& n2) {
  return -law.k_roll_N_m * law.reduced_radius_m * law.reduced_radius_m * n1.cross(n2);
}

// Twisting angle increment by the trapezoid rule (physics.md §3.3): the relative spin about the
// old normal with the angular velocities at the start of the step, and about the new normal with
// those predicted at its end from the old torques.
template <class T>
DUSTAGG_HD T twisting_increment(double dt_s, double inertia_kg_m2, const Vector3<T>& omega_i, const Vector3<T>& omega_j,
                                const Vector3<T>& torque_i_old, const Vector3<T>& torque_j_old,
                                const Vector3<T>& nc_old, const Vector3<T>& nc) {
  const Vector3<T> relative = omega_i - omega_j;
  const Vector3<T> relative_predicted = relative + (dt_s / inertia_kg_m2) * (torque_i_old - torque_j_old);
  return 0.5 * dt_s * (dot(relative, nc_old) + dot(relative_predicted, nc));
}

// Twisting inelasticity: |phi| is clamped to phi_crit on both sides (physics.md §3.5, §10.3).
// Returns the dissipated energy.
template <class T>
DUSTAGG_HD T apply_inelastic_twisting(const ContactLaw& law, T& phi_rad) {
  const T magnitude = math::fabs(phi_rad);
  const auto beyond = magnitude > law.phi_twist_crit_rad;
  if (!any(beyond)) return T(0.0);
  phi_rad = select(beyond, math::sign(phi_rad) * law.phi_twist_crit_rad, phi_rad);
  return select(beyond, clamp_dissipation(law.k_twist_Nm_rad, magnitude, law.phi_twist_crit_rad), T(0.0));
}

// Twisting torque on i, tau_i = -k_t phi nc; j receives -tau_i.
template <class T>
DUSTAGG_HD Vector3<T> twisting_torque(const ContactLaw& law, const T& phi_rad, const Vector3<T>& nc) {
  return -law.k_twist_Nm_rad * phi_rad * nc;
}

// Elastic energies of the three tangential springs.
template <class T>
DUSTAGG_HD T spring_energy(double stiffness, const T& displacement_squared) {
  return 0.5 * stiffness * displacement_squared;
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
