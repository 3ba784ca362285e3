// Material inputs of the contact model (physics.md §1.1), in SI units.
#pragma once

#include <string>

namespace dustagg {

// Which twisting stiffness the contact law uses (physics.md §1.2, §10.4).
enum class TwistingStiffness {
  reduced_shear,  // k_t = m_t (16/3) G* a0^3, the value behind the paper's data (default)
  half_shear,     // k_t = m_t (16/3) (G/2) a0^3, a later revision of the original program
};

struct Material {
  std::string name;
  double radius_m;                          // monomer radius r
  double density_kg_m3;                     // rho
  double surface_energy_J_m2;               // gamma
  double youngs_modulus_Pa;                 // E
  double poisson_ratio;                     // nu
  double critical_rolling_displacement_m;   // xi_crit (not scaled by m_r)
  double viscoelastic_time_s;               // T_vis
  double constant_damping_kg_s;             // kappa (only with constant normal damping)
  double rolling_modifier;                  // m_r, multiplies k_r only
  double sliding_modifier;                  // m_s, multiplies k_s only
  double twisting_modifier;                 // m_t, multiplies k_t only
  TwistingStiffness twisting_stiffness = TwistingStiffness::reduced_shear;
};

// The silicate of Seizinger, Krijt & Kley (2013), Table 1, converted from CGS to SI.
inline Material silicate() {
  Material m;
  m.name = "silicate";
  m.radius_m = 0.6e-6;
  m.density_kg_m3 = 2650.0;
  m.surface_energy_J_m2 = 20e-3;
  m.youngs_modulus_Pa = 54e9;
  m.poisson_ratio = 0.17;
  m.critical_rolling_displacement_m = 2e-9;
  m.viscoelastic_time_s = 1.25e-11;
  m.constant_damping_kg_s = 1e-9;  // 1e-6 g/s
  m.rolling_modifier = 8.0;
  m.sliding_modifier = 2.5;
  m.twisting_modifier = 1.0;
  return m;
}

}  // namespace dustagg
