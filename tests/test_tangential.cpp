// Rolling, sliding and twisting (physics.md §3): exact derivatives, no net force or moment,
// saturation at the critical forces and torques, and the excess work booked as dissipated.
//
// The quasi-static tests drive a contact kinematically in small steps and integrate the work the
// driver does with the trapezoid rule; with N steps its error is O(1/N^2) of the work, so with
// thousands of steps "work = stored + dissipated" holds to better than 1e-3.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "physics/characteristic.hpp"
#include "physics/tangential.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();
const ContactLaw law = sphere_sphere_law(mat);
const double r = mat.radius_m;
const Vec3 z_axis(0, 0, 1);

Vec3 rotate_z(const Vec3& v, double angle) { return Eigen::AngleAxisd(angle, z_axis) * v; }

TEST(Tangential, SlidingForceIsMinusTheGradientOfItsPotential) {
  // Pointers fixed, particle i displaced: F_i = -dU_s/dx_i, with U_s = k_s |xi_s|^2 / 2.
  // Central differences with h = 1e-7 r: truncation ~h^2, cancellation ~1e-16 U/h; tolerance 1e-6.
  const Vec3 n1 = Vec3(-1.0, 0.01, 0.003).normalized(), n2 = Vec3(1.0, 0.02, -0.004).normalized();
  const Vec3 xj = Vec3::Zero(), xi(2 * r - law.delta0_m, 0.01 * r, 0.0);
  const auto potential = [&](const Vec3& x) {
    const Vec3 nc = (x - xj).normalized();
    return spring_energy(law.k_slide_N_m, sliding_displacement(r, n1, n2, nc).squaredNorm());
  };
  const double d = (xi - xj).norm();
  const PairForceTorque<double> ft = sliding_force_torques(law, r, d, n1, n2, Vec3((xi - xj) / d));
  const double h = 1e-7 * r;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = h;
    const double gradient = (potential(xi + e) - potential(xi - e)) / (2 * h);
    EXPECT_NEAR(ft.force_i[k], -gradient, 1e-6 * ft.force_i.norm()) << "component " << k;
  }
}

TEST(Tangential, TorquesAreMinusTheRotationalGradients) {
  // Rotating particle i by a small angle about axis e changes n1 by e x n1 h: tau_i . e = -dU/dh.
  const Vec3 n1 = Vec3(-1.0, 0.01, 0.003).normalized(), n2 = Vec3(1.0, 0.02, -0.004).normalized();
  const Vec3 nc(1, 0, 0);
  const auto energy = [&](const Vec3& a, const Vec3& b) {
    return spring_energy(law.k_slide_N_m, sliding_displacement(r, a, b, nc).squaredNorm()) +
           spring_energy(law.k_roll_N_m, rolling_displacement(law, a, b).squaredNorm());
  };
  const PairForceTorque s = sliding_force_torques(law, r, 2 * r, n1, n2, nc);
  const Vec3 tau_i = s.torque_i + rolling_torque(law, n1, n2);
  const Vec3 tau_j = s.torque_j - rolling_torque(law, n1, n2);
  const double h = 1e-7;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = 1.0;
    const auto turn = [&](const Vec3& n, double angle) { return Eigen::AngleAxisd(angle, e) * n; };
    const double dUi = (energy(turn(n1, h), n2) - energy(turn(n1, -h), n2)) / (2 * h);
    const double dUj = (energy(n1, turn(n2, h)) - energy(n1, turn(n2, -h))) / (2 * h);
    EXPECT_NEAR(tau_i[k], -dUi, 1e-6 * tau_i.norm()) << "axis " << k;
    EXPECT_NEAR(tau_j[k], -dUj, 1e-6 * tau_j.norm()) << "axis " << k;
  }
}

TEST(Tangential, NoNetForceOrMomentOnThePair) {
  // Angular momentum conservation needs d nc x F_i + tau_i + tau_j = 0 exactly; round-off scale
  // is 1e-15 of the largest term.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> tilt(0.0, 0.02);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 nc = Vec3(1.0, tilt(rng), tilt(rng)).normalized();
    const Vec3 n1 = (-nc + Vec3(tilt(rng), tilt(rng), tilt(rng))).normalized();
    const Vec3 n2 = (nc + Vec3(tilt(rng), tilt(rng), tilt(rng))).normalized();
    const double d = 2 * r - law.delta0_m;
    const PairForceTorque s = sliding_force_torques(law, r, d, n1, n2, nc);
    const Vec3 roll = rolling_torque(law, n1, n2);
    const Vec3 twist = twisting_torque(law, 0.01, nc);
    const Vec3 moment = d * nc.cross(s.force_i) + (s.torque_i + roll + twist) + (s.torque_j - roll - twist);
    const double scale = d * s.force_i.norm() + s.torque_i.norm() + roll.norm() + twist.norm();
    EXPECT_LT(moment.norm(), 1e-14 * scale) << "trial " << trial;
  }
}

TEST(Tangential, SlidingSaturatesAtTheCriticalForceAndBooksTheExcessWork) {
  // Both particles turn together about z (a pure sliding motion: n1 + n2 stays 0) to 100 times the
  // critical sliding displacement.
  const Vec3 nc(1, 0, 0);
  const double d = 2 * r;
  const CharacteristicScales s = characteristic_scales(mat);
  Vec3 n1(-1, 0, 0), n2(1, 0, 0);
  const double total_angle = 100 * law.xi_slide_crit_m / (2 * r);
  const int steps = 20000;
  const double dtheta = total_angle / steps;
  double work = 0.0, dissipated = 0.0;
  Vec3 torque_sum_old = Vec3::Zero();
  for (int k = 0; k < steps; ++k) {
    n1 = rotate_z(n1, dtheta);
    n2 = rotate_z(n2, dtheta);
    dissipated += apply_inelastic_sliding(law, r, n1, n2, nc);
    const PairForceTorque ft = sliding_force_torques(law, r, d, n1, n2, nc);
    const Vec3 torque_sum = ft.torque_i + ft.torque_j;
    work += -0.5 * (torque_sum_old + torque_sum).dot(z_axis) * dtheta;  // the driver balances the torques
    torque_sum_old = torque_sum;
    if (k == steps - 1) {
      EXPECT_NEAR(sliding_displacement(r, n1, n2, nc).norm() / law.xi_slide_crit_m, 1.0, 1e-9);
      // |F| = k_s |xi_s| |dn . nc| r / d = F_s,crit up to the tilt of the pointers (O(xi/r)^2).
      EXPECT_NEAR(ft.force_i.norm() / s.sliding_force_crit_N, 1.0, 1e-6);
    }
  }
  const double stored = spring_energy(law.k_slide_N_m, sliding_displacement(r, n1, n2, nc).squaredNorm());
  EXPECT_GT(dissipated, 0.9 * work);
  EXPECT_NEAR((stored + dissipated) / work, 1.0, 1e-3);
  // The excess work is the saturated force times the excess displacement: 99 xi_s,crit.
  EXPECT_NEAR(dissipated / (s.sliding_force_crit_N * 99 * law.xi_slide_crit_m), 1.0, 1e-2);
}

TEST(Tangential, TwistingSaturatesAtTheCriticalTorqueOnBothSides) {
  for (double sign : {1.0, -1.0}) {
    const Vec3 nc(1, 0, 0);
    double phi = 0.0, work = 0.0, dissipated = 0.0, torque_old = 0.0;
    const double total = sign * 100 * law.phi_twist_crit_rad;
    const int steps = 20000;
    for (int k = 0; k < steps; ++k) {
      phi += total / steps;
      dissipated += apply_inelastic_twisting(law, phi);
      const double torque = twisting_torque(law, phi, nc).dot(nc);
      work += -0.5 * (torque_old + torque) * total / steps;
      torque_old = torque;
    }
    EXPECT_DOUBLE_EQ(phi, sign * law.phi_twist_crit_rad);  // physics.md §10.3: both signs clamp
    EXPECT_NEAR(std::fabs(torque_old), characteristic_scales(mat).twisting_torque_crit_Nm, 1e-12 * std::fabs(torque_old));
    EXPECT_NEAR((spring_energy(law.k_twist_Nm_rad, phi * phi) + dissipated) / work, 1.0, 1e-3);
  }
}

TEST(Tangential, RollingNinetyDegreesDissipatesTheRollingEnergy) {
  // Particle i rolls without slipping around a fixed particle j (Dominik & Tielens' definition of
  // E_roll). Rolling i by 90 degrees relative to j is an orbit of 45 degrees for equal spheres (i turns
  // twice the orbital angle), and moves the rolling displacement along a path of pi R / 2.
  // Before saturation the spring takes up xi_crit of that path (0.4 %) elastically: tolerance 1 %.
  const CharacteristicScales s = characteristic_scales(mat);
  Vec3 n2(1, 0, 0);  // j does not turn (its pointer moves only by the inelastic correction)
  const int steps = 20000;
  const double orbit = 0.25 * math::pi();
  double dissipated = 0.0, work = 0.0, torque_old = 0.0;
  Vec3 n1(-1, 0, 0);
  for (int k = 1; k <= steps; ++k) {
    const double theta = orbit * k / steps;
    const Vec3 nc(std::cos(theta), std::sin(theta), 0.0);
    n1 = rotate_z(n1, 2 * orbit / steps);
    EXPECT_LT(sliding_displacement(r, n1, n2, nc).norm(), 1e-3 * law.xi_slide_crit_m) << "pure rolling";
    dissipated += apply_inelastic_rolling(law, n1, n2);
    const double torque = rolling_torque(law, n1, n2).dot(z_axis);
    work += -0.5 * (torque_old + torque) * 2 * orbit / steps;
    torque_old = torque;
  }
  EXPECT_NEAR(dissipated / s.rolling_energy_J, 1.0, 1e-2);
  EXPECT_NEAR(std::fabs(torque_old) / s.rolling_torque_crit_Nm, 1.0, 1e-3);
  const double stored = spring_energy(law.k_roll_N_m, rolling_displacement(law, n1, n2).squaredNorm());
  EXPECT_NEAR((stored + dissipated) / work, 1.0, 1e-3);
}

}  // namespace
}  // namespace dustagg
