// Monomer-wall contacts (physics.md §7.2): the sphere-wall law with R = r, sliding by an anchor that
// follows the monomer past the limit, rolling against the wall's fixed pointer.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/jkr.hpp"
#include "physics/wall.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();
const ContactLaw wall = sphere_wall_law(mat);
const double r = mat.radius_m;
const Vec3 up(0, 1, 0);  // wall normal, monomer above

TEST(Wall, EquilibriumHeightIsRadiusMinusWallDelta0) {
  const double height = r - wall.delta0_m;
  const double a = jkr_contact_radius(wall, wall_compression(r, height));
  EXPECT_NEAR(jkr_normal_force(wall, a) / wall.pull_off_force_N, 0.0, 1e-12);
}

TEST(Wall, SlidingSaturatesExactlyAndBooksTheExcess) {
  // The monomer slides along x without turning; the anchor follows once |xi_s| > xi_s,crit.
  Vec3 x(0, r - wall.delta0_m, 0);
  const Vec3 n1 = -up;
  Vec3 anchor = x + r * n1;
  const int steps = 10000;
  const double total = 100 * wall.xi_slide_crit_m;
  double work = 0.0, dissipated = 0.0, force_old = 0.0;
  for (int k = 0; k < steps; ++k) {
    x.x() += total / steps;
    dissipated += apply_inelastic_wall_sliding(wall, r, x, n1, anchor, up);
    const Vec3 xi = wall_sliding_displacement(r, x, n1, anchor, up);
    const WallForceTorque ft = wall_sliding_force_torque(wall, r, xi, n1);
    work += -0.5 * (force_old + ft.force.x()) * total / steps;
    force_old = ft.force.x();
    // The torque is that of the force at the contact point x + r n1.
    EXPECT_NEAR((ft.torque - (r * n1).cross(ft.force)).norm(), 0.0, 1e-25);
  }
  const Vec3 xi = wall_sliding_displacement(r, x, n1, anchor, up);
  EXPECT_NEAR(xi.norm() / wall.xi_slide_crit_m, 1.0, 1e-12);
  EXPECT_NEAR(std::fabs(force_old), wall.k_slide_N_m * wall.xi_slide_crit_m, 1e-12 * std::fabs(force_old));
  EXPECT_NEAR((spring_energy(wall.k_slide_N_m, xi.squaredNorm()) + dissipated) / work, 1.0, 1e-3);
}

TEST(Wall, RollingTorqueIsTheGradientAndSaturates) {
  // A monomer rolling on the wall about z: n1 turns, the wall's pointer stays +nw.
  Vec3 n1 = -up;
  const int steps = 10000;
  const double total_angle = 100 * wall.xi_roll_crit_m / wall.reduced_radius_m;
  double work = 0.0, dissipated = 0.0, torque_old = 0.0;
  for (int k = 0; k < steps; ++k) {
    n1 = Eigen::AngleAxisd(total_angle / steps, Vec3(0, 0, 1)) * n1;
    dissipated += apply_inelastic_wall_rolling(wall, n1, up);
    const double torque = wall_rolling_torque(wall, n1, up).z();
    work += -0.5 * (torque_old + torque) * total_angle / steps;
    torque_old = torque;
  }
  const Vec3 xi = wall_rolling_displacement(wall, n1, up);
  EXPECT_NEAR(xi.norm() / wall.xi_roll_crit_m, 1.0, 1e-9);
  // |n1 x nw| = |n1 + nw| cos(theta/2) with theta = xi_crit / R = 3.3e-3: the torque is below
  // k_r R xi_crit by theta^2 / 8 = 1.4e-6.
  EXPECT_NEAR(std::fabs(torque_old) / (wall.k_roll_N_m * wall.reduced_radius_m * wall.xi_roll_crit_m), 1.0, 1e-5);
  EXPECT_NEAR((spring_energy(wall.k_roll_N_m, xi.squaredNorm()) + dissipated) / work, 1.0, 1e-3);
}

}  // namespace
}  // namespace dustagg
