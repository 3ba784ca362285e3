// The velocity-Verlet rotation (core/physics/verlet.hpp): the series forms of small turns give the same
// quaternion as the closed form (Eigen's angle-axis) to round-off, on both sides of the switches at
// h = 1e-4 and h = 0.1 (h: half the turn). A unit quaternion's components are at most 1, and q is
// renormalised after the product, so the two differ by a few roundings of 1: 4e-16. A series cut one
// term short errs by h^8/8! = 2.5e-13 just below h = 0.1. The renormalisation takes out most of a short
// series' error (which mostly changes the length): what is left, about h^5/4!, is 1.3e-13 at a turn of
// 1e-2 if the series to h^2 were taken there. The renormalisation keeps |q| at 1 to round-off.
#include <gtest/gtest.h>

#include <random>

#include "physics/verlet.hpp"

namespace dustagg {
namespace {

constexpr double dt_s = 1e-10;
constexpr double inertia_kg_m2 = 1e-28;
const VerletFactors verlet = verlet_factors(dt_s, 1e-15, inertia_kg_m2);  // the mass plays no part in a turn

Quat closed_form_turn(const Quat& q, const Vec3& spin_rad_s) {
  Quat turned = Quat(Eigen::AngleAxisd(spin_rad_s.norm() * dt_s, spin_rad_s.normalized())) * q;
  turned.normalize();
  return turned;
}

TEST(Verlet, TheRotationOfASmallTurnIsTheClosedFormToRoundOff) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss;
  const auto random_vector = [&] { return Vec3(gauss(rng), gauss(rng), gauss(rng)); };
  for (const double turn_rad : {1e-12, 1e-6, 1.999e-4, 2.001e-4, 1e-3, 1e-2, 0.05, 0.1, 0.1999, 0.2001, 0.5, 2.0, 3.1}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Quat q = Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
      const Vec3 spin_rad_s = random_vector().normalized() * (turn_rad / dt_s);
      // The torque adds tau dt / (2I) to the spin; here it is given as all of it, the spin as zero.
      const Vec3 torque_Nm = spin_rad_s * (2.0 * inertia_kg_m2 / dt_s);
      const Quat expected = closed_form_turn(q, spin_rad_s);
      for (const Quat& got : {rotated_orientation(q, spin_rad_s, Vec3::Zero(), verlet),
                              rotated_orientation(q, Vec3::Zero(), torque_Nm, verlet)})
        EXPECT_LT((got.coeffs() - expected.coeffs()).cwiseAbs().maxCoeff(), 4e-16) << "turn " << turn_rad << " rad";
    }
  }
}

TEST(Verlet, TheOrientationStaysAUnitQuaternionOverManyTurns) {
  // 1e5 turns of 1e-3 rad: unrenormalised, |q| would walk by some 1e-16 a step (about 3e-14 after them);
  // renormalised it stays within a few roundings of 1. An orientation given off unit length comes back unit.
  const Vec3 spin_rad_s = Vec3(0.3, -0.5, 0.8).normalized() * (1e-3 / dt_s);
  Quat q = Quat(0.6, 0.2, -0.7, 0.1).normalized();
  for (int step = 0; step < 100000; ++step) q = rotated_orientation(q, spin_rad_s, Vec3::Zero(), verlet);
  EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  const Quat off_unit(Quat(0.6, 0.2, -0.7, 0.1).coeffs() * 1.1);
  EXPECT_NEAR(rotated_orientation(off_unit, spin_rad_s, Vec3::Zero(), verlet).norm(), 1.0, 1e-15);
}

TEST(Verlet, NoSpinOrANonFiniteOneLeavesTheOrientation) {
  const Quat q = Quat(0.3, -0.1, 0.8, 0.2).normalized();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Vec3& spin : {Vec3(Vec3::Zero()), Vec3(nan, 0.0, 0.0)})
    EXPECT_EQ(rotated_orientation(q, spin, Vec3::Zero(), verlet).coeffs(), q.coeffs());
}

}  // namespace
}  // namespace dustagg
