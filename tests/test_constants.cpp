// The derived constants of physics.md §1.2 for silicate.
//
// Two checks per constant: (1) against an independent evaluation of the closed form in CGS from the
// Table 1 inputs, to relative 1e-10 (only the order of floating-point operations differs, so the
// agreement is at round-off; 1e-10 leaves room for cbrt/pow differences); (2) against the value printed
// in physics.md, to the precision it is printed with (4-5 significant digits: relative 5e-4).
#include <gtest/gtest.h>

#include <cmath>

#include "physics/characteristic.hpp"
#include "physics/contact_law.hpp"

namespace dustagg {
namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double closed_form_tolerance = 1e-10;
constexpr double printed_tolerance = 5e-4;

// CGS -> SI factors.
constexpr double cm = 1e-2, g = 1e-3, dyn = 1e-5, erg = 1e-7, Ba = 0.1;

struct CgsSilicate {
  double r = 6e-5, rho = 2.65, gamma = 20.0, E = 5.4e11, nu = 0.17, xi = 2e-7, T_vis = 1.25e-11;
  double E_star = E / (2 * (1 - nu * nu));
  double G = E / (2 * (1 + nu));
  double G_star = G / (2 * (2 - nu));
  double R = r / 2;
  double m = 4.0 / 3.0 * pi * r * r * r * rho;
  double a0 = std::pow(9 * pi * gamma * R * R / E_star, 1.0 / 3.0);
  double delta0 = a0 * a0 / (3 * R);
  double delta_c = a0 * a0 / (2 * std::pow(6.0, 1.0 / 3.0) * R);
  double F_c = 3 * pi * gamma * R;
  double k_r = 8 * 4 * F_c / R;
  double k_s = 2.5 * 8 * G_star * a0;
  double k_t = 16.0 / 3.0 * G_star * a0 * a0 * a0;
  double k_t_half = 16.0 / 3.0 * (G / 2) * a0 * a0 * a0;
  double C_vis = 2 * T_vis * E_star / (nu * nu);
  double P_s = 2 * pi * std::sqrt(m / k_s);
  double T_n = 2 * pi * std::sqrt(5 * m / (6 * E_star * a0));
};

void expect_close(double value, double expected, double tolerance, const char* what) {
  EXPECT_NEAR(value / expected, 1.0, tolerance) << what << ": " << value << " vs " << expected;
}

TEST(Constants, ClosedFormsInCgsAgreeToRoundOff) {
  const CgsSilicate c;
  const Material mat = silicate();
  const ContactLaw law = sphere_sphere_law(mat);
  const Monomer mono = make_monomer(mat);
  const CharacteristicScales s = characteristic_scales(mat);
  const double t = closed_form_tolerance;
  expect_close(effective_modulus_Pa(mat), c.E_star * Ba, t, "E*");
  expect_close(shear_modulus_Pa(mat), c.G * Ba, t, "G");
  expect_close(effective_shear_modulus_Pa(mat), c.G_star * Ba, t, "G*");
  expect_close(law.reduced_radius_m, c.R * cm, t, "R");
  expect_close(mono.mass_kg, c.m * g, t, "m");
  expect_close(mono.inertia_kg_m2, 0.4 * c.m * c.r * c.r * g * cm * cm, t, "I");
  expect_close(law.a0_m, c.a0 * cm, t, "a0");
  expect_close(law.delta0_m, c.delta0 * cm, t, "delta0");
  expect_close(s.equilibrium_distance_m, (2 * c.r - c.delta0) * cm, t, "d_eq");
  expect_close(law.delta_c_m, c.delta_c * cm, t, "delta_c");
  expect_close(law.pull_off_force_N, c.F_c * dyn, t, "F_c");
  expect_close(law.k_roll_N_m, c.k_r * dyn / cm, t, "k_r");
  expect_close(law.k_slide_N_m, c.k_s * dyn / cm, t, "k_s");
  expect_close(law.k_twist_Nm_rad, c.k_t * erg, t, "k_t");
  expect_close(law.xi_roll_crit_m, c.xi * cm, t, "xi_crit");
  expect_close(law.xi_slide_crit_m, (2 - c.nu) / (16 * pi) * c.a0 * cm, t, "xi_s,crit");
  expect_close(law.phi_twist_crit_rad, 1 / (16 * pi), t, "phi_crit");
  expect_close(law.viscoelastic_C_kg_m_s, c.C_vis * g / cm, t, "C_vis");
  expect_close(s.rolling_energy_J, 6 * pi * pi * c.gamma * c.R * c.xi * 8 * erg, t, "E_roll");
  expect_close(s.rolling_torque_crit_Nm, c.k_r * c.R * c.xi * dyn * cm, t, "M_r,crit");
  expect_close(s.sliding_force_crit_N, c.k_s * (2 - c.nu) / (16 * pi) * c.a0 * dyn, t, "F_s,crit");
  expect_close(s.twisting_torque_crit_Nm, c.k_t / (16 * pi) * dyn * cm, t, "M_t,crit");
  expect_close(s.contact_time_s, std::sqrt(c.m * c.delta_c / c.F_c), t, "t_c");
  expect_close(s.normal_period_s, c.T_n, t, "T_n");
  expect_close(s.sliding_period_s, c.P_s, t, "P_s");
  expect_close(s.dt_max_s, 0.05 * c.P_s, t, "dt_max");
  expect_close(s.contact_break_distance_m, (2 * c.r + c.delta_c) * cm, t, "break distance");

  Material half = mat;
  half.twisting_stiffness = TwistingStiffness::half_shear;
  expect_close(sphere_sphere_law(half).k_twist_Nm_rad, c.k_t_half * erg, t, "k_t (G/2 variant)");
}

TEST(Constants, MatchTheValuesPrintedInPhysicsMd) {
  const Material mat = silicate();
  const ContactLaw law = sphere_sphere_law(mat);
  const Monomer mono = make_monomer(mat);
  const CharacteristicScales s = characteristic_scales(mat);
  const double t = printed_tolerance;
  expect_close(effective_modulus_Pa(mat), 2.7804e11 * Ba, t, "E*");
  expect_close(shear_modulus_Pa(mat), 2.3077e11 * Ba, t, "G");
  expect_close(effective_shear_modulus_Pa(mat), 6.3052e10 * Ba, t, "G*");
  expect_close(mono.mass_kg, 2.3977e-12 * g, t, "m");
  expect_close(mono.inertia_kg_m2, 3.4526e-21 * g * cm * cm, t, "I");
  expect_close(law.a0_m, 1.2233e-6 * cm, t, "a0");
  expect_close(law.delta0_m, 1.6627e-8 * cm, t, "delta0");
  expect_close(s.equilibrium_distance_m, 1.199834e-4 * cm, 1e-6, "d_eq");
  expect_close(law.delta_c_m, 1.3725e-8 * cm, t, "delta_c");
  expect_close(law.pull_off_force_N, 5.6549e-3 * dyn, t, "F_c");
  expect_close(s.energy_unit_J, 7.7612e-11 * erg, t, "F_c delta_c");
  expect_close(s.breaking_energy_J, 1.1972e-10 * erg, t, "E_break");
  expect_close(law.k_roll_N_m, 6031.9 * dyn / cm, t, "k_r");
  expect_close(law.k_slide_N_m, 1.5426e6 * dyn / cm, t, "k_s");
  expect_close(law.k_twist_Nm_rad, 6.1555e-7 * erg, t, "k_t");
  expect_close(law.xi_slide_crit_m, 4.4535e-8 * cm, t, "xi_s,crit");
  expect_close(law.phi_twist_crit_rad, 0.019894, t, "phi_crit");
  expect_close(s.rolling_energy_J, 5.685e-8 * erg, t, "E_roll");
  expect_close(s.rolling_torque_crit_Nm, 3.619e-8 * dyn * cm, t, "M_r,crit");
  expect_close(s.sliding_force_crit_N, 0.06870 * dyn, t, "F_s,crit");
  expect_close(s.twisting_torque_crit_Nm, 1.225e-8 * dyn * cm, t, "M_t,crit");
  expect_close(law.viscoelastic_C_kg_m_s, 240.51 * g / cm, t, "C_vis");
  expect_close(law.viscoelastic_C_kg_m_s * law.a0_m, 2.942e-4 * g, t, "C_vis a0");
  expect_close(s.contact_time_s, 2.412e-9, t, "t_c");
  expect_close(s.normal_period_s, 1.5229e-8, t, "T_n");
  expect_close(s.sliding_period_s, 7.833e-9, t, "P_s");
  expect_close(s.dt_max_s, 3.917e-10, t, "dt_max");
  expect_close(s.sticking_velocity_estimate_m_s, 7.18 * cm, 1e-3, "v_c (3 digits printed)");
  expect_close(s.contact_break_distance_m, 1.200137e-4 * cm, 1e-6, "break distance");
}

TEST(Constants, ModifiersMultiplyOnlyTheirStiffness) {
  Material plain = silicate();
  plain.rolling_modifier = plain.sliding_modifier = plain.twisting_modifier = 1.0;
  const ContactLaw base = sphere_sphere_law(plain);
  const ContactLaw mod = sphere_sphere_law(silicate());
  EXPECT_DOUBLE_EQ(mod.k_roll_N_m, 8.0 * base.k_roll_N_m);
  EXPECT_DOUBLE_EQ(mod.k_slide_N_m, 2.5 * base.k_slide_N_m);
  EXPECT_DOUBLE_EQ(mod.k_twist_Nm_rad, base.k_twist_Nm_rad);
  // Critical displacements do not scale with the modifiers.
  EXPECT_DOUBLE_EQ(mod.xi_roll_crit_m, base.xi_roll_crit_m);
  EXPECT_DOUBLE_EQ(mod.xi_slide_crit_m, base.xi_slide_crit_m);
  EXPECT_DOUBLE_EQ(mod.phi_twist_crit_rad, base.phi_twist_crit_rad);
  expect_close(base.k_roll_N_m, 754.0 * dyn / cm, printed_tolerance, "k_r (m_r = 1)");
  expect_close(base.k_slide_N_m, 6.170e5 * dyn / cm, printed_tolerance, "k_s (m_s = 1)");
}

}  // namespace
}  // namespace dustagg
