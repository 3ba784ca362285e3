// The constants of one kind of contact (sphere-sphere or sphere-wall), precomputed on the host.
//
// Every derived constant of physics.md §1.2 that a force evaluation needs is computed here, once.
// A sphere-sphere contact of equal monomers has reduced radius R = r/2; a sphere-wall contact R = r
// (physics.md §7.2). The struct is plain data so it can be copied into kernels.
#pragma once

#include "material.hpp"
#include "portability.hpp"

namespace dustagg {

struct ContactLaw {
  double reduced_radius_m;     // R
  double a0_m;                 // equilibrium contact radius (9 pi gamma R^2 / E*)^(1/3)
  double a0_32;                // a0^(3/2), m^(3/2): the constant of the JKR compression
  double delta0_m;             // equilibrium compression a0^2 / (3R)
  double delta_c_m;            // critical pull-off extension a0^2 / (2 6^(1/3) R)
  double pull_off_force_N;     // F_c = 3 pi gamma R
  double potential_scale_J;     // 4 6^(1/3) F_c delta_c, the scale of the JKR potential
  double a_break_m;            // contact radius at breaking, a(-delta_c) = a0 / 6^(2/3)
  double newton_start_c2;      // (a0 - a_break) / sqrt(delta_c + delta0), for the solver's start value
  double k_roll_N_m;           // k_r = m_r 4 F_c / R
  double k_slide_N_m;          // k_s = m_s 8 G* a0
  double k_twist_Nm_rad;       // k_t = m_t (16/3) G* a0^3 (or the G/2 variant)
  double xi_roll_crit_m;       // xi_crit
  double xi_slide_crit_m;      // (2 - nu) / (16 pi) a0
  double phi_twist_crit_rad;   // 1 / (16 pi)
  double viscoelastic_C_kg_m_s;  // C_vis = 2 T_vis E* / nu^2 (paper Eq. 1)
  double constant_damping_kg_s;  // kappa (Seizinger et al. 2012)
  int newton_iterations = 0;     // numerics: 0 = iterate the contact radius to round-off, else exactly this many
};

DUSTAGG_FORMULAS_BEGIN
// E* = E / (2 (1 - nu^2)), the effective modulus of two equal spheres.
inline double effective_modulus_Pa(const Material& mat) {
  return mat.youngs_modulus_Pa / (2.0 * (1.0 - mat.poisson_ratio * mat.poisson_ratio));
}
// G = E / (2 (1 + nu)), the shear modulus.
inline double shear_modulus_Pa(const Material& mat) {
  return mat.youngs_modulus_Pa / (2.0 * (1.0 + mat.poisson_ratio));
}
// G* = G / (2 (2 - nu)), the effective shear modulus of two equal spheres.
inline double effective_shear_modulus_Pa(const Material& mat) {
  return shear_modulus_Pa(mat) / (2.0 * (2.0 - mat.poisson_ratio));
}

inline ContactLaw make_contact_law(const Material& mat, double reduced_radius_m) {
  using math::pi;
  const double e_star = effective_modulus_Pa(mat);
  const double g_star = effective_shear_modulus_Pa(mat);
  const double R = reduced_radius_m;
  const double gamma = mat.surface_energy_J_m2;
  const double cbrt6 = math::cbrt(6.0);

  ContactLaw law{};
  law.reduced_radius_m = R;
  law.a0_m = math::cbrt(9.0 * pi() * gamma * R * R / e_star);
  const double a0 = law.a0_m;
  law.a0_32 = a0 * math::sqrt(a0);
  law.delta0_m = a0 * a0 / (3.0 * R);
  law.delta_c_m = a0 * a0 / (2.0 * cbrt6 * R);
  law.pull_off_force_N = 3.0 * pi() * gamma * R;
  law.potential_scale_J = 4.0 * cbrt6 * law.pull_off_force_N * law.delta_c_m;
  law.a_break_m = a0 / (cbrt6 * cbrt6);
  law.newton_start_c2 = (a0 - law.a_break_m) / math::sqrt(law.delta_c_m + law.delta0_m);
  law.k_roll_N_m = mat.rolling_modifier * 4.0 * law.pull_off_force_N / R;
  law.k_slide_N_m = mat.sliding_modifier * 8.0 * g_star * a0;
  const double twist_shear =
      mat.twisting_stiffness == TwistingStiffness::reduced_shear ? g_star : 0.5 * shear_modulus_Pa(mat);
  law.k_twist_Nm_rad = mat.twisting_modifier * (16.0 / 3.0) * twist_shear * a0 * a0 * a0;
  law.xi_roll_crit_m = mat.critical_rolling_displacement_m;
  law.xi_slide_crit_m = (2.0 - mat.poisson_ratio) / (16.0 * pi()) * a0;
  law.phi_twist_crit_rad = 1.0 / (16.0 * pi());
  law.viscoelastic_C_kg_m_s = 2.0 * mat.viscoelastic_time_s * e_star / (mat.poisson_ratio * mat.poisson_ratio);
  law.constant_damping_kg_s = mat.constant_damping_kg_s;
  return law;
}

// The two contact laws of a material: monomer-monomer (R = r/2) and monomer-wall (R = r).
inline ContactLaw sphere_sphere_law(const Material& mat) { return make_contact_law(mat, 0.5 * mat.radius_m); }
inline ContactLaw sphere_wall_law(const Material& mat) { return make_contact_law(mat, mat.radius_m); }
DUSTAGG_FORMULAS_END

// Mass and moment of inertia of one monomer.
struct Monomer {
  double radius_m;
  double mass_kg;         // (4/3) pi r^3 rho
  double inertia_kg_m2;   // (2/5) m r^2
};

DUSTAGG_FORMULAS_BEGIN
inline Monomer make_monomer(const Material& mat) {
  const double r = mat.radius_m;
  const double mass = 4.0 / 3.0 * math::pi() * r * r * r * mat.density_kg_m3;
  return Monomer{r, mass, 0.4 * mass * r * r};
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
