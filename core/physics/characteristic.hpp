// Characteristic scales of a material (physics.md §1.2), derived from its contact law: energies,
// critical forces and torques, time scales and the largest admissible time step. Host-side.
#pragma once

#include "contact_law.hpp"
#include "jkr.hpp"

namespace dustagg {

struct CharacteristicScales {
  double energy_unit_J;              // F_c delta_c
  double breaking_energy_J;          // E_break = U(-delta_c) - U(delta0)
  double make_break_loss_J;          // U(-delta_c) - U(0), lost per make-break cycle
  double rolling_energy_J;           // E_roll = (pi/2) R k_r xi_crit = 6 pi^2 gamma R xi_crit m_r
  double rolling_torque_crit_Nm;     // k_r R xi_crit
  double sliding_force_crit_N;       // k_s xi_s,crit
  double twisting_torque_crit_Nm;    // k_t phi_crit
  double contact_time_s;             // t_c = sqrt(m delta_c / F_c)
  double normal_period_s;            // T_n = 2 pi sqrt(5 m / (6 E* a0))
  double sliding_period_s;           // P_s = 2 pi sqrt(m / k_s)
  double dt_max_s;                   // 0.05 P_s, the largest time step accepted
  double dt_default_s;               // P_s / 40
  double sticking_velocity_estimate_m_s;  // Dominik & Paszun: 1.07 (gamma/R)^(5/6) rho^(-1/2) E*^(-1/3)
  double contact_make_distance_m;    // 2r
  double contact_break_distance_m;   // 2r + delta_c
  double equilibrium_distance_m;     // d_eq = 2r - delta0
};

DUSTAGG_FORMULAS_BEGIN
inline CharacteristicScales characteristic_scales(const Material& mat) {
  const ContactLaw law = sphere_sphere_law(mat);
  const Monomer mono = make_monomer(mat);
  const double a_zero_compression = jkr_contact_radius(law, 0.0);
  CharacteristicScales s{};
  s.energy_unit_J = law.pull_off_force_N * law.delta_c_m;
  s.breaking_energy_J = jkr_potential(law, law.a_break_m) - jkr_potential(law, law.a0_m);
  s.make_break_loss_J = jkr_potential(law, law.a_break_m) - jkr_potential(law, a_zero_compression);
  s.rolling_energy_J = 0.5 * pi * law.reduced_radius_m * law.k_roll_N_m * law.xi_roll_crit_m;
  s.rolling_torque_crit_Nm = law.k_roll_N_m * law.reduced_radius_m * law.xi_roll_crit_m;
  s.sliding_force_crit_N = law.k_slide_N_m * law.xi_slide_crit_m;
  s.twisting_torque_crit_Nm = law.k_twist_Nm_rad * law.phi_twist_crit_rad;
  s.contact_time_s = math::sqrt(mono.mass_kg * law.delta_c_m / law.pull_off_force_N);
  s.normal_period_s = 2.0 * pi * math::sqrt(5.0 * mono.mass_kg / (6.0 * effective_modulus_Pa(mat) * law.a0_m));
  s.sliding_period_s = 2.0 * pi * math::sqrt(mono.mass_kg / law.k_slide_N_m);
  s.dt_max_s = 0.05 * s.sliding_period_s;
  s.dt_default_s = s.sliding_period_s / 40.0;
  s.sticking_velocity_estimate_m_s = 1.07 * math::pow(mat.surface_energy_J_m2 / law.reduced_radius_m, 5.0 / 6.0) /
                                     (math::sqrt(mat.density_kg_m3) * math::cbrt(effective_modulus_Pa(mat)));
  s.contact_make_distance_m = 2.0 * mat.radius_m;
  s.contact_break_distance_m = 2.0 * mat.radius_m + law.delta_c_m;
  s.equilibrium_distance_m = 2.0 * mat.radius_m - law.delta0_m;
  return s;
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
