// Hard cases stay numerically stable (docs/stability.md), on the reference engine: very fast and
// grazing collisions, dt at its limit, tangential springs driven far past their limits, contacts that
// break and re-form many times, and a particle far outside the sample.
#include <gtest/gtest.h>

#include <cmath>

#include "experiments/pair_collision.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();
const CharacteristicScales scales = characteristic_scales(mat);
const double r = mat.radius_m;

EngineFactory reference_factory() {
  return [](const EngineConfig& c, Particles p) -> std::unique_ptr<Engine> {
    return std::make_unique<reference::ReferenceEngine>(c, std::move(p));
  };
}

PairCollisionResult collide(double speed, double offset, double dt_s, DampingModel damping = DampingModel::viscoelastic) {
  PairCollisionSetup s;
  s.engine = {mat, {damping, true, true, true}, dt_s, 12, {}, {}};
  s.speed_m_s = speed;
  s.offset = offset;
  return run_pair_collision(s, reference_factory());
}

TEST(Stability, HeadOnAt60And100MetresPerSecondBouncesAndConverges) {
  for (const double speed : {60.0, 100.0}) {
    const PairCollisionResult at_default = collide(speed, 0.0, scales.dt_default_s);
    const PairCollisionResult finer = collide(speed, 0.0, scales.dt_default_s / 4);
    ASSERT_TRUE(at_default.restitution && finer.restitution) << speed << " m/s did not separate";
    EXPECT_GT(*at_default.restitution, 0.0);
    EXPECT_LT(*at_default.restitution, 1.0);
    // Peak overlap well inside the sphere: the model (small-strain JKR) is being pushed, not broken.
    EXPECT_LT(at_default.peak_compression_m, 0.1 * r) << speed << " m/s";
    // Converges: the default dt is within 3 % of dt/4 (second order: the error at dt/4 is 1/16 of it).
    EXPECT_NEAR(*at_default.restitution / *finer.restitution, 1.0, 0.03) << speed << " m/s";
    EXPECT_TRUE(std::isfinite(at_default.energy.total()));
  }
}

TEST(Stability, TimeStepAtTheStabilityLimitStaysClose) {
  // dt = 0.05 P_s, the largest accepted, twice the default: the error of a second-order scheme is about
  // 4x the default's 0.5 % at 10 m/s; measured 4.4 % (docs/accuracy.md). Bounded, not blowing up: 6 %.
  const PairCollisionResult at_limit = collide(10.0, 0.0, scales.dt_max_s);
  const PairCollisionResult converged = collide(10.0, 0.0, scales.dt_default_s / 8);
  ASSERT_TRUE(at_limit.restitution && converged.restitution);
  EXPECT_NEAR(*at_limit.restitution / *converged.restitution, 1.0, 0.06);
  const PairCollisionResult undamped = collide(1.0, 0.3, scales.dt_max_s, DampingModel::none);
  EXPECT_NEAR(undamped.energy.total() / undamped.initial_energy_J, 1.0, 0.02);
}

TEST(Stability, GrazingCollisionsAtOffset099KeepTheLedgerClosed) {
  for (const double speed : {1.0, 10.0, 30.0}) {
    const PairCollisionResult g = collide(speed, 0.99, scales.dt_default_s, DampingModel::none);
    EXPECT_TRUE(std::isfinite(g.energy.total()));
    // Without damping only the inelastic limits dissipate, and they are booked: the total stays.
    EXPECT_NEAR(g.energy.total() / g.initial_energy_J, 1.0, 1e-2) << speed << " m/s";
  }
}

// Two monomers in equilibrium contact, one of them spun about the given axis at omega.
Particles spun_pair(const Vec3& axis, double omega) {
  const double d_eq = 2.0 * r - sphere_sphere_law(mat).delta0_m;
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero());
  p.add(Vec3(d_eq, 0, 0), Vec3::Zero(), omega * axis);
  return p;
}

TEST(Stability, TangentialSpringsDrivenToAHundredTimesTheirLimits) {
  // Rolling (spin about z), twisting (about the contact normal x): the relative rotation over the run
  // reaches 100x the critical angle; sliding: a relative velocity along y does the same for xi_s.
  const ContactLaw law = sphere_sphere_law(mat);
  const double rolling_angle = 100.0 * law.xi_roll_crit_m / law.reduced_radius_m, twisting_angle = 100.0 * law.phi_twist_crit_rad;
  const double duration = 200 * scales.dt_default_s;
  struct Drive {
    const char* name;
    Particles start;
    double EnergyLedger::*channel;
  };
  Particles sliding = spun_pair(Vec3::UnitZ(), 0.0);
  sliding.velocity_m_s[1] = Vec3(0, 100.0 * law.xi_slide_crit_m / duration, 0);
  for (Drive d : {Drive{"rolling", spun_pair(Vec3::UnitZ(), rolling_angle / duration), &EnergyLedger::dissipated_rolling_J},
                  Drive{"twisting", spun_pair(Vec3::UnitX(), twisting_angle / duration), &EnergyLedger::dissipated_twisting_J},
                  Drive{"sliding", sliding, &EnergyLedger::dissipated_sliding_J}}) {
    reference::ReferenceEngine engine({mat, {DampingModel::none, true, true, true}, scales.dt_default_s, 12, {}, {}}, d.start);
    const double initial = engine.energies().total();
    for (int k = 0; k < 2000; ++k) engine.step();
    const EnergyLedger e = engine.energies();
    EXPECT_TRUE(std::isfinite(e.total())) << d.name;
    EXPECT_GT(e.*d.channel, 0.0) << d.name << ": the limit was not reached";
    // The ledger closes to the integrator's error, which converges with dt: for the rolling drive 1.1 %
    // at the default dt, 0.38 % at dt/2, 0.04 % at dt/4 (the spin turns the pair fast). 1.5 %.
    EXPECT_NEAR(e.total() / initial, 1.0, 1.5e-2) << d.name;
    for (std::size_t p = 0; p < 2; ++p) EXPECT_TRUE(engine.particles().position_m[p].allFinite());
  }
}

TEST(Stability, ContactsThatBreakAndReformManyTimesKeepTheLedgerClosed) {
  // A monomer between a floor and a ceiling 6 r apart at 6 m/s, undamped: every bounce makes and
  // breaks a wall contact (0.4 us of flight between them); the hysteresis of each is booked.
  const std::vector<Wall> walls{{Vec3::Zero(), Vec3::UnitY(), 1e300}, {Vec3(0, 6 * r, 0), -Vec3::UnitY(), 1e300}};
  Particles p;
  p.add(Vec3(0, 3 * r, 0), Vec3(0, 6.0, 0));
  reference::ReferenceEngine engine({mat, {DampingModel::none, true, true, true}, scales.dt_default_s, 12, walls, {}}, p);
  const double initial = engine.energies().total();
  int makes = 0;
  bool touching = false;
  for (int k = 0; k < 60000; ++k) {
    engine.step();
    const EngineState s = engine.state();
    const bool now = s.wall_contacts[0].active || s.wall_contacts[1].active;
    makes += now && !touching;
    touching = now;
  }
  EXPECT_GE(makes, 20);
  // The integrator's error over ~30 impacts at 6 m/s: -1.1 % at the default dt, +0.1 % at dt/2 and
  // dt/4 (what remains is the mid-step booking of each make and break). 2 %.
  EXPECT_NEAR(engine.energies().total() / initial, 1.0, 2e-2) << makes << " contacts made";
}

TEST(Stability, ParticleFarOutsideTheSampleIsHandled) {
  // A monomer a metre away (1e6 radii) beside a touching pair: the cell list must neither crash nor
  // pair it with anything, and the pair evolves as it would alone.
  Particles alone = spun_pair(Vec3::UnitZ(), 1e5), with_far = alone;
  with_far.add(Vec3(1.0, -0.5, 0.25), Vec3(100.0, 0, 0));
  const EngineConfig c{mat, {}, scales.dt_default_s, 12, {}, {}};
  reference::ReferenceEngine a(c, alone), b(c, with_far);
  for (int k = 0; k < 500; ++k) a.step(), b.step();
  EXPECT_EQ(a.particles().position_m[1], b.particles().position_m[1]);
  EXPECT_EQ(b.contact_count(), 1u);
  EXPECT_NEAR(b.particles().position_m[2].x(), 1.0 + 100.0 * 500 * scales.dt_default_s, 1e-9);
}

}  // namespace
}  // namespace dustagg
