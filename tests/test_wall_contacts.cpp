// Monomer-wall contacts in the reference engine (physics.md §7.2): a monomer resting on the floor stays
// at rest, the head-on sticking velocity on a wall is the energy balance of the sphere-wall law, an
// oblique impact keeps the energy ledger closed, a side wall ends at its top and is touched from its
// front only, and a wall contact's history survives state() / restore().
#include <gtest/gtest.h>

#include <cmath>

#include "physics/characteristic.hpp"
#include "physics/jkr.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();
const double r = mat.radius_m;
const ContactLaw wall_law = sphere_wall_law(mat);
const Wall floor_wall{Vec3::Zero(), Vec3::UnitY(), 1e300};

EngineConfig config_with(DampingModel damping, std::vector<Wall> walls) {
  return {mat, {damping, true, true, true}, characteristic_scales(mat).dt_default_s, 12, std::move(walls), {}};
}

Particles one_monomer(const Vec3& x, const Vec3& v) {
  Particles p;
  p.add(x, v);
  return p;
}

TEST(WallContacts, MonomerInEquilibriumOnTheFloorStaysAtRest) {
  // Placed at the equilibrium height r - delta0_w, as the RBD generator places floor monomers.
  reference::ReferenceEngine engine(config_with(DampingModel::viscoelastic, {floor_wall}),
                                    one_monomer(Vec3(0, r - wall_law.delta0_m, 0), Vec3::Zero()));
  double fastest = 0.0;
  for (int k = 0; k < 20000; ++k) {
    engine.step();
    fastest = std::max(fastest, engine.particles().velocity_m_s[0].norm());
  }
  // The residual force is the Newton solve's round-off (~1e-12 F_c); 1e-9 m/s is 1e-8 of v_stick.
  EXPECT_LT(fastest, 1e-9);
  EXPECT_EQ(engine.state().wall_contacts.at(0).active, 1);
}

// Drops a monomer head-on onto the floor; true if it is still in contact after 4 microseconds.
bool sticks_to_floor(double speed_m_s) {
  reference::ReferenceEngine engine(config_with(DampingModel::none, {floor_wall}),
                                    one_monomer(Vec3(0, r + 0.5 * speed_m_s * config_with(DampingModel::none, {}).dt_s, 0),
                                                Vec3(0, -speed_m_s, 0)));
  for (int k = 0; k < 20000; ++k) engine.step();
  return engine.state().wall_contacts.at(0).active == 1;
}

TEST(WallContacts, HeadOnStickingVelocityWithoutDampingIsTheWallEnergyBalance) {
  // The make-break loss of the sphere-wall law, U(-delta_c,w) - U(0), against the monomer's own
  // kinetic energy (the wall does not move): v = sqrt(2 loss / m).
  const double loss = jkr_potential(wall_law, wall_law.a_break_m) - jkr_potential(wall_law, jkr_contact_radius(wall_law, 0.0));
  const double analytic = std::sqrt(2.0 * loss / make_monomer(mat).mass_kg);
  // 2 % either side: the pair test finds the sticking velocity within 0.5 % of its energy balance.
  EXPECT_TRUE(sticks_to_floor(0.98 * analytic)) << analytic;
  EXPECT_FALSE(sticks_to_floor(1.02 * analytic)) << analytic;
}

TEST(WallContacts, ObliqueImpactKeepsTheEnergyLedgerClosed) {
  // 2 m/s at 45 degrees with spin: rolling, sliding and twisting on the wall all act, no damping.
  Particles p = one_monomer(Vec3(0, r, 0), Vec3(std::sqrt(2.0), -std::sqrt(2.0), 0));
  p.angular_velocity_rad_s[0] = Vec3(0, 2.0 / r, 1.0 / r);
  reference::ReferenceEngine engine(config_with(DampingModel::none, {floor_wall}), p);
  const double initial = engine.energies().total();
  double dissipated_tangential = 0.0;
  for (int k = 0; k < 5000; ++k) engine.step();
  const EnergyLedger e = engine.energies();
  dissipated_tangential = e.dissipated_rolling_J + e.dissipated_sliding_J + e.dissipated_twisting_J;
  EXPECT_GT(dissipated_tangential, 0.0);  // the tangential limits were reached
  // Velocity Verlet's energy error at the default dt stays below 1 % of the impact energy (the pair
  // collisions' residual at 2 m/s is a few 1e-3).
  EXPECT_NEAR(e.total() / initial, 1.0, 1e-2);
}

TEST(WallContacts, SideWallEndsAtItsTop) {
  // A monomer moving along +x through the plane x = 0 of a wall facing -x: above the wall's top it
  // passes, below it bounces or sticks.
  const Wall side{Vec3::Zero(), -Vec3::UnitX(), 5 * r};
  for (const double height : {3 * r, 8 * r}) {
    reference::ReferenceEngine engine(config_with(DampingModel::viscoelastic, {side}),
                                      one_monomer(Vec3(-2 * r, height, 0), Vec3(5.0, 0, 0)));
    for (int k = 0; k < 10000; ++k) engine.step();
    if (height < 5 * r) EXPECT_LT(engine.particles().position_m[0].x(), 0.0);
    else EXPECT_GT(engine.particles().position_m[0].x(), 10 * r);
  }
}

TEST(WallContacts, AMonomerBehindASideWallPassesBelowItsTopUntouched) {
  // The case that stopped an erosion run of issue 19 with a non-finite state: a monomer that left the
  // box over a side wall's top drifts down behind the wall (here 5 r behind the wall facing -x at x = 0,
  // whose top is at 5 r), slowly, past the top's height. Nothing touches it: its velocity stays as it was.
  const Wall side{Vec3::Zero(), -Vec3::UnitX(), 5 * r};
  const Vec3 v(0.0, -1.0, 0.0);
  reference::ReferenceEngine engine(config_with(DampingModel::viscoelastic, {side}), one_monomer(Vec3(5 * r, 5.5 * r, 0), v));
  const int steps = static_cast<int>(std::ceil(2 * r / (1.0 * characteristic_scales(mat).dt_default_s)));  // 2 r down
  for (int k = 0; k < steps; ++k) engine.step();
  EXPECT_LT(engine.particles().position_m[0].y(), 4 * r);  // it went below the top
  EXPECT_EQ(engine.particles().velocity_m_s[0], v);
  EXPECT_EQ(engine.energies().dissipated_contact_J, 0.0);
  // From the front the same wall is touched (the monomer 0.5 r in front of it, moving towards it).
  reference::ReferenceEngine front(config_with(DampingModel::viscoelastic, {side}),
                                   one_monomer(Vec3(-1.5 * r, 3 * r, 0), Vec3(1.0, 0, 0)));
  for (int k = 0; k < steps; ++k) front.step();
  EXPECT_NE(front.particles().velocity_m_s[0].x(), 1.0);
}

TEST(WallContacts, HistorySurvivesStateAndRestore) {
  Particles p = one_monomer(Vec3(0, r, 0), Vec3(0.3, -0.3, 0));
  const EngineConfig config = config_with(DampingModel::viscoelastic, {floor_wall});
  reference::ReferenceEngine a(config, p);
  for (int k = 0; k < 100; ++k) a.step();
  ASSERT_EQ(a.state().wall_contacts.at(0).active, 1);
  reference::ReferenceEngine b(config, p);
  b.restore(a.state());
  for (int k = 0; k < 300; ++k) a.step(), b.step();
  EXPECT_EQ(a.particles().position_m[0], b.particles().position_m[0]);
  EXPECT_EQ(a.particles().angular_velocity_rad_s[0], b.particles().angular_velocity_rad_s[0]);
}

}  // namespace
}  // namespace dustagg
