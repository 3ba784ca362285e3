// The velocity-Verlet rotation (core/physics/verlet.hpp): the series forms of small turns give the same
// quaternion as the closed form (Eigen's angle-axis) to round-off, on both sides of the switches at
// h = 1e-4 and h = 0.1 (h: half the turn). A unit quaternion's components are at most 1, and q is
// renormalised after the product, so the two differ by a few roundings of 1: 4e-16. A series cut one
// term short errs by h^8/8! = 2.5e-13 just below h = 0.1. The renormalisation takes out most of a short
// series' error (which mostly changes the length): what is left, about h^5/4!, is 1.3e-13 at a turn of
// 1e-2 if the series to h^2 were taken there. The renormalisation keeps |q| at 1 to round-off.
#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <vector>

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

#if defined(DUSTAGG_HOST_LANES)
TEST(Verlet, ABatchInLanesTurnsEachParticleAsItTurnsAlone) {
  // The host corrector turns lane_count particles at once, each form of the turn computed where a lane
  // needs it and selected lane by lane: every mixture of the forms in one batch must give each lane the
  // bits of its own particle's scalar turn (a lane that took a neighbour's form, or a selection the wrong
  // way round, would differ in the last bits at least). The cases: no spin, a turn of 1e-6 rad (series to
  // h^2), 1e-3 rad (series to h^8), 0.5 rad (closed form), a non-finite spin, and an orientation 10 %
  // off unit length (renormalised by division, not by the Newton step).
  const Quat unit = Quat(0.6, 0.2, -0.7, 0.1).normalized();
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    Quat q;
    Vec3 spin_rad_s;
  };
  const std::vector<Case> cases{{unit, Vec3::Zero()},           {unit, axis * (1e-6 / dt_s)},
                                {unit, axis * (1e-3 / dt_s)},   {unit, axis * (0.5 / dt_s)},
                                {unit, Vec3(nan, 0.0, 0.0)},    {Quat(unit.coeffs() * 1.1), axis * (1e-3 / dt_s)}};
  const int n = static_cast<int>(cases.size());
  for (int first = 0; first < n; ++first)
    for (int stride = 1; stride < n; ++stride) {
      const auto lane_case = [&](int l) { return cases[(first + l * stride) % n]; };
      const auto lanes = [&](const auto& value) { return Lanes([&](auto l) { return value(lane_case(int(l))); }); };
      const Eigen::Quaternion<Lanes> q(lanes([](const Case& c) { return c.q.w(); }), lanes([](const Case& c) { return c.q.x(); }),
                                       lanes([](const Case& c) { return c.q.y(); }), lanes([](const Case& c) { return c.q.z(); }));
      const Vector3<Lanes> spin(lanes([](const Case& c) { return c.spin_rad_s.x(); }), lanes([](const Case& c) { return c.spin_rad_s.y(); }),
                                lanes([](const Case& c) { return c.spin_rad_s.z(); }));
      const Eigen::Quaternion<Lanes> got = rotated_orientation(q, spin, Vector3<Lanes>::Zero(), verlet);
      for (int l = 0; l < lane_count; ++l) {
        const Quat alone = rotated_orientation(lane_case(l).q, lane_case(l).spin_rad_s, Vec3::Zero(), verlet);
        EXPECT_EQ(Eigen::Vector4d(got.w()[l], got.x()[l], got.y()[l], got.z()[l]), Eigen::Vector4d(alone.w(), alone.x(), alone.y(), alone.z()))
            << "lane " << l << " of the batch from case " << first << " by " << stride;
      }
    }
}
#endif

TEST(Verlet, NoSpinOrANonFiniteOneLeavesTheOrientation) {
  const Quat q = Quat(0.3, -0.1, 0.8, 0.2).normalized();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Vec3& spin : {Vec3(Vec3::Zero()), Vec3(nan, 0.0, 0.0)})
    EXPECT_EQ(rotated_orientation(q, spin, Vec3::Zero(), verlet).coeffs(), q.coeffs());
}

}  // namespace
}  // namespace dustagg
