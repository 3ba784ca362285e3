// Two-grain collisions on the reference engine: sticking velocity, conservation laws, energy
// bookkeeping, breaking at the pull-off extension, and errors that are never silent.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

#include "experiments/pair_collision.hpp"
#include "physics/characteristic.hpp"
#include "physics/jkr.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

const EngineFactory reference_factory = [](const EngineConfig& config, Particles particles) -> std::unique_ptr<Engine> {
  return std::make_unique<reference::ReferenceEngine>(config, std::move(particles));
};

PairCollisionSetup setup_for(double speed, double offset, DampingModel damping, double dt_fraction = 1.0) {
  PairCollisionSetup s;
  s.engine.material = silicate();
  s.engine.effects.damping = damping;
  s.engine.dt_s = characteristic_scales(s.engine.material).dt_default_s * dt_fraction;
  s.speed_m_s = speed;
  s.offset = offset;
  return s;
}

TEST(PairCollision, HeadOnStickingVelocityWithoutDampingIsTheEnergyBalance) {
  // Sticking below v = sqrt(2 (U(-delta_c) - U(0)) / mu), mu = m/2 (physics.md §9 #5): 11.0 cm/s.
  const Material mat = silicate();
  const double analytic = std::sqrt(2 * characteristic_scales(mat).make_break_loss_J / (0.5 * make_monomer(mat).mass_kg));
  EXPECT_NEAR(analytic, 0.110, 0.0005);
  const StickingVelocity v = find_sticking_velocity(setup_for(1.0, 0.0, DampingModel::none), reference_factory);
  EXPECT_LE(v.lowest_bouncing_m_s - v.highest_sticking_m_s, 1e-3 * v.lowest_bouncing_m_s);
  EXPECT_NEAR(v.highest_sticking_m_s / analytic, 1.0, 5e-3);
}

TEST(PairCollision, AnOverdampedPairIsReportedAsStickingAtEverySpeedTheStepResolves) {
  // At T_vis = 5e-11 s (4 x silicate's) the viscoelastic force holds the pair at every speed up to the
  // step's limit 0.1 r / dt (306 m/s at the default dt): the search must stop there and say so, not ask
  // the step for a speed it cannot resolve.
  PairCollisionSetup setup = setup_for(1.0, 0.0, DampingModel::viscoelastic);
  setup.engine.material.viscoelastic_time_s = 5e-11;
  const double limit_m_s = highest_resolved_speed_m_s(setup.engine);
  EXPECT_NEAR(limit_m_s, 0.1 * setup.engine.material.radius_m / setup.engine.dt_s, 1e-12 * limit_m_s);
  try {
    find_sticking_velocity(setup, reference_factory);
    ADD_FAILURE() << "an overdamped pair has no sticking velocity below the step's limit";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(fmt::format("sticks at every speed up to {:.4g} m/s", limit_m_s)), std::string::npos)
        << e.what();
  }
}

TEST(PairCollision, MomentumAndAngularMomentumAreConservedToRoundOff) {
  // Every pair force is applied as +F and -F and the pair's moments cancel exactly (tangential.hpp),
  // and velocity Verlet conserves both for such forces; what remains is round-off, which grows
  // like sqrt(steps) * 1e-16 of the largest term: 1e-12 of the scale m v r covers 1e4 steps.
  const Material mat = silicate();
  const Monomer mono = make_monomer(mat);
  struct Case {
    double speed, offset;
    DampingModel damping;
  };
  for (const Case c : {Case{1.0, 0.0, DampingModel::viscoelastic}, Case{5.0, 0.5, DampingModel::viscoelastic},
                       Case{20.0, 0.9, DampingModel::constant}, Case{0.05, 0.7, DampingModel::none}}) {
    const PairCollisionSetup setup = setup_for(c.speed, c.offset, c.damping);
    const double momentum_scale = mono.mass_kg * c.speed;
    const double angular_scale = momentum_scale * mat.radius_m;
    double max_momentum = 0.0, max_angular_change = 0.0;
    Vec3 angular_initial = Vec3::Zero();
    bool first = true;
    run_pair_collision(setup, reference_factory, [&](const Engine& e) {
      const Particles& p = e.particles();
      Vec3 momentum = Vec3::Zero(), angular = Vec3::Zero();
      for (std::size_t k = 0; k < p.size(); ++k) {
        momentum += mono.mass_kg * p.velocity_m_s[k];
        angular += mono.mass_kg * p.position_m[k].cross(p.velocity_m_s[k]) + mono.inertia_kg_m2 * p.angular_velocity_rad_s[k];
      }
      if (first) angular_initial = angular;
      first = false;
      max_momentum = std::max(max_momentum, momentum.norm());
      max_angular_change = std::max(max_angular_change, (angular - angular_initial).norm());
    });
    EXPECT_LT(max_momentum, 1e-12 * momentum_scale) << "speed " << c.speed << " offset " << c.offset;
    EXPECT_LT(max_angular_change, 1e-12 * angular_scale) << "speed " << c.speed << " offset " << c.offset;
  }
}

TEST(PairCollision, EnergyBalanceOfADampedOffCentreCollisionConvergesWithDt) {
  // Dissipated by channel + kinetic + elastic = initial energy: within 1 % at the default dt, and the
  // residual shrinks as dt does (the make/break events and the lagged damping rate are O(dt)).
  double previous = 1.0;
  for (double fraction : {1.0, 0.5, 0.25}) {
    const PairCollisionResult r =
        run_pair_collision(setup_for(1.0, 0.5, DampingModel::viscoelastic, fraction), reference_factory);
    ASSERT_FALSE(r.stuck);
    EXPECT_GT(r.energy.dissipated_damping_J, 0.0);
    EXPECT_GT(r.energy.dissipated_sliding_J, 0.0);
    const double residual = std::fabs(energy_residual(r));
    EXPECT_LT(residual, 1e-2) << "dt fraction " << fraction;
    EXPECT_LT(residual, previous) << "dt fraction " << fraction;
    previous = residual;
  }
}

TEST(PairCollision, BounceHasRestitutionBelowOneAndStickHasNone) {
  const PairCollisionResult bounce = run_pair_collision(setup_for(5.0, 0.0, DampingModel::viscoelastic), reference_factory);
  ASSERT_FALSE(bounce.stuck);
  ASSERT_TRUE(bounce.restitution && bounce.contact_duration_s);
  EXPECT_GT(*bounce.restitution, 0.0);
  EXPECT_LT(*bounce.restitution, 1.0);
  const PairCollisionResult stick = run_pair_collision(setup_for(0.05, 0.0, DampingModel::viscoelastic), reference_factory);
  EXPECT_TRUE(stick.stuck);
  EXPECT_TRUE(stick.settled);  // the viscoelastic damping kills the normal vibration
  EXPECT_FALSE(stick.restitution.has_value());
}

TEST(PairCollision, AContactPulledApartBreaksAtMinusDeltaC) {
  // Two grains in equilibrium contact, separating at 0.3 m/s (above the 0.11 m/s that binds them).
  const Material mat = silicate();
  const ContactLaw law = sphere_sphere_law(mat);
  const double d_eq = characteristic_scales(mat).equilibrium_distance_m;
  Particles p;
  p.add(Vec3(0.5 * d_eq, 0, 0), Vec3(0.15, 0, 0));
  p.add(Vec3(-0.5 * d_eq, 0, 0), Vec3(-0.15, 0, 0));
  // dt = P_s/4000: the grains move apart by < 0.5 % of delta_c per step, so a break rule off by 1 %
  // would show.
  EngineConfig config{mat, {DampingModel::none, true, true, true}, characteristic_scales(mat).dt_default_s / 100, 12, {}, {}};
  reference::ReferenceEngine engine(config, p);
  ASSERT_EQ(engine.contacts().size(), 1u);
  double last_compression = 0.0;
  while (!engine.contacts().empty()) {
    last_compression = engine.contacts().front().compression_m;
    engine.step();
    ASSERT_LT(engine.step_count(), 100000);
  }
  const Particles& q = engine.particles();
  const double compression_at_break = 2 * mat.radius_m - (q.position_m[0] - q.position_m[1]).norm();
  EXPECT_GE(last_compression, -law.delta_c_m);
  EXPECT_LT(compression_at_break, -law.delta_c_m);
  // The crossing is caught in the step it happens: within one step's travel of -delta_c.
  EXPECT_LT(last_compression - compression_at_break, 0.5 * config.dt_s);  // relative speed < 0.5 m/s
  // The last evaluated state lies on the attractive branch beyond the force minimum (a < 0.63 a0),
  // between the pull-off force -F_c and the -5/9 F_c of the breaking point.
  const double last_force = jkr_normal_force(law, jkr_contact_radius(law, last_compression)) / law.pull_off_force_N;
  EXPECT_GT(last_force, -1.0);
  EXPECT_LE(last_force, -5.0 / 9.0 + 1e-12);
}

TEST(PairCollision, LargestCompressionOfAnUndampedHeadOnImpactIsTheEnergyBalance) {
  // Without damping or tangential springs a contact keeps KE + U(a) from its first evaluation on: at
  // the deepest point the grains are at rest, so U(a_max) = mu v1^2 / 2 + U(a(delta1)), mu = m/2, with
  // the relative speed v1 and compression delta1 of the first step in contact, and delta_max =
  // delta(a_max) (jkr.hpp). (Taking delta = 0 and the approach speed instead differs by the attraction's
  // work over the part of a step in which the contact forms: 1.5e-5 of the kinetic energy here.)
  const Material mat = silicate();
  const ContactLaw law = sphere_sphere_law(mat);
  const double mu = 0.5 * make_monomer(mat).mass_kg;
  PairCollisionSetup setup = setup_for(1.0, 0.0, DampingModel::none, 0.1);
  setup.engine.effects = {DampingModel::none, false, false, false};
  reference::ReferenceEngine engine(setup.engine, pair_collision_particles(setup));
  double target_J = 0.0, largest_m = 0.0;
  bool touched = false;
  while (!touched || engine.contact_count() > 0) {
    engine.step();
    ASSERT_LT(engine.step_count(), 100000);
    if (engine.contact_count() == 0) continue;
    if (!touched) {
      const Particles& p = engine.particles();
      const double v1 = (p.velocity_m_s[0] - p.velocity_m_s[1]).norm();
      target_J = 0.5 * mu * v1 * v1 + jkr_potential(law, jkr_contact_radius(law, engine.contacts().front().compression_m));
      touched = true;
    }
    // The engine's reduction is the largest compression of its contact snapshot.
    ASSERT_EQ(engine.max_compression_m(), engine.contacts().front().compression_m) << "step " << engine.step_count();
    largest_m = std::max(largest_m, engine.max_compression_m());
  }
  double low = law.a0_m, high = 10 * law.a0_m;  // U rises monotonically beyond a0, the force-free radius
  ASSERT_GT(jkr_potential(law, high), target_J);
  for (int it = 0; it < 200; ++it) (jkr_potential(law, 0.5 * (low + high)) < target_J ? low : high) = 0.5 * (low + high);
  const double expected_m = jkr_compression(law, 0.5 * (low + high));
  EXPECT_GT(expected_m, 2 * law.delta0_m);  // the impact presses well beyond equilibrium
  // dt = P_s/400: Verlet's energy error scales as dt^2 (a restitution error of 0.4 % at P_s/40,
  // docs/accuracy.md, so ~1e-4 of the energy here, 4e-5 of delta_max since U grows about as
  // delta^(5/2)), and over a contact of T ~ 200 steps, delta ~ sin(pi t / T), the sampled peak lies
  // within (pi dt / 2T)^2 / 2 ~ 3e-5 of the true one. Measured: 5e-6.
  EXPECT_NEAR(largest_m / expected_m, 1.0, 1e-4);
}

TEST(PairCollision, ContactCapacityOverflowIsAnError) {
  const Material mat = silicate();
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero());
  for (int k = 0; k < 3; ++k) {
    Vec3 direction = Vec3::Zero();
    direction[k] = 1.0;
    p.add(1.9 * mat.radius_m * direction, Vec3::Zero());
  }
  EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 2, {}, {}};
  try {
    reference::ReferenceEngine engine(config, p);
    FAIL() << "three contacts on particle 0 exceeded a capacity of two without an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particle 0"), std::string::npos) << e.what();
  }
}

TEST(PairCollision, NonFiniteStateNamesParticleAndStep) {
  PairCollisionSetup setup = setup_for(1.0, 0.0, DampingModel::viscoelastic);
  Particles p = pair_collision_particles(setup);
  p.velocity_m_s[1].x() = std::numeric_limits<double>::quiet_NaN();
  reference::ReferenceEngine engine(setup.engine, p);
  try {
    engine.step();
    FAIL() << "a NaN velocity went unnoticed";
  } catch (const NonFiniteState& e) {
    EXPECT_EQ(e.particle, 1u);
    EXPECT_EQ(e.step, 1);  // the state after the first step
  }
}

TEST(PairCollision, InvalidSetupsAreRefusedWithTheReason) {
  const auto reason = [](PairCollisionSetup s) -> std::string {
    try {
      validate(s);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  PairCollisionSetup s = setup_for(1.0, 0.0, DampingModel::viscoelastic);
  EXPECT_EQ(reason(s), "");
  s.speed_m_s = -1.0;
  EXPECT_NE(reason(s).find("speed"), std::string::npos);
  s.speed_m_s = std::numeric_limits<double>::infinity();
  EXPECT_NE(reason(s).find("speed"), std::string::npos);
  s = setup_for(1.0, 1.0, DampingModel::viscoelastic);
  EXPECT_NE(reason(s).find("offset"), std::string::npos);
  s = setup_for(1.0, 0.0, DampingModel::viscoelastic, 2.01);  // 2.01 P_s/40 > 0.05 P_s
  EXPECT_NE(reason(s).find("stability limit"), std::string::npos);
}

}  // namespace
}  // namespace dustagg
