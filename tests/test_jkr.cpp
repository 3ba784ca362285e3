// JKR normal interaction: the identities of physics.md §9 #4, the potential of §2.3, and the contact
// radius solver over the whole range of compressions a contact can have.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/characteristic.hpp"
#include "physics/jkr.hpp"

namespace dustagg {
namespace {

const ContactLaw law = sphere_sphere_law(silicate());
// The solver stops at relative step 1e-14 in sqrt(a); a is then good to a few 1e-14, so identities
// evaluated through it hold to 1e-12 (allowing for the ~10 operations of each force formula).
constexpr double solver_tolerance = 1e-12;

TEST(Jkr, EquilibriumContactRadiusAndZeroForce) {
  const double a = jkr_contact_radius(law, law.delta0_m);
  EXPECT_NEAR(a / law.a0_m, 1.0, solver_tolerance);
  EXPECT_NEAR(jkr_normal_force(law, a) / law.pull_off_force_N, 0.0, solver_tolerance);
}

TEST(Jkr, TouchingPoint) {
  const double a = jkr_contact_radius(law, 0.0);
  EXPECT_NEAR(a / law.a0_m, std::pow(2.0 / 3.0, 2.0 / 3.0), solver_tolerance);
  EXPECT_NEAR(a / law.a0_m, 0.7631, 1e-4);  // value printed in physics.md
  EXPECT_NEAR(jkr_normal_force(law, a) / law.pull_off_force_N, -8.0 / 9.0, solver_tolerance);
}

TEST(Jkr, BreakingPoint) {
  // At delta = -delta_c the branch has a vertical tangent (d delta / da = 0), where Newton converges
  // only linearly; the start value must make it exact anyway.
  const double a = jkr_contact_radius(law, -law.delta_c_m);
  EXPECT_NEAR(a / law.a0_m, 1.0 / std::pow(6.0, 2.0 / 3.0), solver_tolerance);
  EXPECT_NEAR(a / law.a0_m, 0.3029, 1e-4);
  EXPECT_NEAR(jkr_normal_force(law, a) / law.pull_off_force_N, -5.0 / 9.0, solver_tolerance);
  // Beyond breaking the solver stays on the branch end instead of producing NaN.
  EXPECT_DOUBLE_EQ(jkr_contact_radius(law, -2.0 * law.delta_c_m), a);
}

TEST(Jkr, MinimumForceIsMinusPullOffForce) {
  // dF/du = 0 at u^(3/2) = 1/2: a = 4^(-1/3) a0 = 0.630 a0, where F = -F_c.
  const double u = std::pow(0.25, 1.0 / 3.0);
  EXPECT_NEAR(u, 0.630, 1e-3);
  EXPECT_NEAR(jkr_normal_force(law, u * law.a0_m) / law.pull_off_force_N, -1.0, 1e-14);
  // And it is a minimum.
  for (double du : {-1e-3, 1e-3})
    EXPECT_GT(jkr_normal_force(law, (u + du) * law.a0_m), jkr_normal_force(law, u * law.a0_m));
}

TEST(Jkr, PotentialValuesInNaturalUnits) {
  const double unit = law.pull_off_force_N * law.delta_c_m;
  // Printed to 4 decimals in physics.md §2.3.
  EXPECT_NEAR(jkr_potential(law, law.a0_m) / unit, -1.4537, 1e-4);
  EXPECT_NEAR(jkr_potential(law, jkr_contact_radius(law, 0.0)) / unit, -0.8466, 1e-4);
  EXPECT_NEAR(jkr_potential(law, law.a_break_m) / unit, 0.0889, 1e-4);
  EXPECT_DOUBLE_EQ(jkr_potential(law, 0.0), 0.0);
}

TEST(Jkr, BreakingAndMakeBreakEnergies) {
  const CharacteristicScales s = characteristic_scales(silicate());
  EXPECT_NEAR(s.breaking_energy_J / s.energy_unit_J, 1.5426, 1e-4);  // §9 #2
  EXPECT_NEAR(s.breaking_energy_J, 1.1972e-17, 1e-21);              // 1.1972e-10 erg
  EXPECT_NEAR(s.make_break_loss_J / s.energy_unit_J, 0.9355, 1e-4);  // §2.4
}

TEST(Jkr, ForceIsTheDerivativeOfThePotential) {
  // dU/d(delta) = F by central differences. The step h = 1e-6 delta_c gives a truncation error
  // ~h^2 U''' ~ 1e-12 and a cancellation error ~1e-16 U / h ~ 1e-10 relative: tolerance 1e-7.
  const double h = 1e-6 * law.delta_c_m;
  for (double delta : {-0.9 * law.delta_c_m, -0.3 * law.delta_c_m, 0.0, law.delta0_m, 10 * law.delta0_m,
                       100 * law.delta0_m}) {
    const double dU = jkr_potential(law, jkr_contact_radius(law, delta + h)) -
                      jkr_potential(law, jkr_contact_radius(law, delta - h));
    const double force = jkr_normal_force(law, jkr_contact_radius(law, delta));
    EXPECT_NEAR(dU / (2 * h), force, 1e-7 * law.pull_off_force_N + 1e-7 * std::fabs(force)) << "delta = " << delta;
  }
}

TEST(Jkr, SolverResidualOverTheWholeRange) {
  // From breaking (-delta_c) to a quarter radius of compression (r/4, far beyond any collision):
  // the compression recomputed from the solved radius matches to round-off of its two terms,
  // and the radius stays on the stable branch (a >= a_break).
  const double r = silicate().radius_m;
  const double lo = -law.delta_c_m, hi = 0.25 * r;
  int samples = 0;
  for (int k = 0; k <= 4000; ++k) {
    // Dense near breaking (where convergence is hardest), then geometric up to r/4.
    const double delta = k <= 2000 ? lo + (law.delta_c_m + 10 * law.delta0_m) * std::pow(k / 2000.0, 3)
                                   : 10 * law.delta0_m * std::pow(hi / (10 * law.delta0_m), (k - 2000) / 2000.0);
    const double a = jkr_contact_radius(law, delta);
    ASSERT_GE(a, law.a_break_m * (1 - 1e-15)) << "delta = " << delta;
    // Round-off scale: the two terms a^2/R and (2/3) a0^1.5 a^0.5 / R that cancel in delta(a).
    const double term_scale = a * a / law.reduced_radius_m;
    EXPECT_NEAR(jkr_compression(law, a), delta, 1e-13 * term_scale + 1e-14 * law.delta_c_m) << "delta = " << delta;
    ++samples;
  }
  EXPECT_EQ(samples, 4001);
}

TEST(Jkr, ContactMakeAndBreakRules) {
  EXPECT_FALSE(jkr_contact_forms(0.0));   // touching is not yet contact: d < 2r is required
  EXPECT_TRUE(jkr_contact_forms(1e-30));
  EXPECT_FALSE(jkr_contact_breaks(law, -law.delta_c_m));  // exactly at pull-off the contact holds
  EXPECT_TRUE(jkr_contact_breaks(law, -law.delta_c_m * (1 + 1e-12)));
}

TEST(Jkr, WallLawHasReducedRadiusR) {
  const Material mat = silicate();
  const ContactLaw wall = sphere_wall_law(mat);
  EXPECT_DOUBLE_EQ(wall.reduced_radius_m, mat.radius_m);
  EXPECT_NEAR(wall.a0_m / law.a0_m, std::pow(2.0, 2.0 / 3.0), 1e-14);  // a0,w = 2^(2/3) a0
  EXPECT_NEAR(wall.pull_off_force_N / law.pull_off_force_N, 2.0, 1e-14);  // F_c,w = 2 F_c
  EXPECT_NEAR(wall.delta_c_m, wall.a0_m * wall.a0_m / (2 * std::cbrt(6.0) * mat.radius_m), 1e-25);
  EXPECT_NEAR(jkr_contact_radius(wall, wall.delta0_m) / wall.a0_m, 1.0, solver_tolerance);
}

}  // namespace
}  // namespace dustagg
