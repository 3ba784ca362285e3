// Erosion bookkeeping and projectile placement (physics.md §7): epsilon on constructed contact graphs,
// placement statistics, and a real impact in which a slow monomer sticks to a cake (epsilon = -1).
#include <gtest/gtest.h>

#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "erosion/counting.hpp"
#include "erosion/erosion_run.hpp"
#include "erosion/experiment.hpp"
#include "erosion/sweep.hpp"
#include "erosion/placement.hpp"
#include "generators/generators.hpp"
#include "physics/characteristic.hpp"
#include "physics/contact_law.hpp"
#include "reference/reference_engine.hpp"
#include "test_scenes.hpp"

namespace dustagg {
namespace {

ErosionGraph chain_graph(std::size_t n_target, std::size_t n_projectile, bool cake) {
  ErosionGraph g;
  g.n_monomers = n_target + n_projectile;
  g.n_target = n_target;
  g.cake = cake;
  return g;
}

TEST(ErosionCount, ProjectileThatSticksToACakeGivesMinusOne) {
  ErosionGraph g = chain_graph(3, 1, true);
  g.floor_held = {0};
  g.contacts = {{0, 1}, {1, 2}, {2, 3}};  // monomer 3 (the projectile) stuck on top of the column
  const ErosionCount c = count_erosion(g, 10);
  EXPECT_DOUBLE_EQ(c.epsilon, -1.0);
  EXPECT_EQ(c.accreted_projectile, 1u);
  EXPECT_EQ(c.eroded_target, 0u);
}

TEST(ErosionCount, ProjectileThatKnocksOutAFreeMonomerGivesPlusOne) {
  ErosionGraph g = chain_graph(4, 1, true);
  g.floor_held = {0};
  g.contacts = {{0, 1}, {1, 2}};  // monomer 3 knocked loose, the projectile (4) bounced off
  const ErosionCount c = count_erosion(g, 10);
  EXPECT_DOUBLE_EQ(c.epsilon, 1.0);
  EXPECT_EQ(c.eroded_target, 1u);
  EXPECT_EQ(c.bounced_projectile, 1u);
  EXPECT_EQ(c.accreted_projectile, 0u);
}

TEST(ErosionCount, AggregateFragmentsOfNineAndTenSitOnEachSideOfTheThreshold) {
  // Target: a fragment of 10 monomers (0-9) and one of 9 (10-18); the projectile (19) stuck to the 10.
  ErosionGraph g = chain_graph(19, 1, false);
  for (int k = 0; k < 9; ++k) g.contacts.emplace_back(k, k + 1);
  for (int k = 10; k < 18; ++k) g.contacts.emplace_back(k, k + 1);
  g.contacts.emplace_back(9, 19);
  const ErosionCount at_ten = count_erosion(g, 10);
  EXPECT_DOUBLE_EQ(at_ten.epsilon, 19.0 - 11.0);      // the 9 count as eroded
  EXPECT_DOUBLE_EQ(at_ten.epsilon_max, 19.0 - 11.0);  // the largest fragment has 11
  const ErosionCount at_nine = count_erosion(g, 9);
  EXPECT_DOUBLE_EQ(at_nine.epsilon, 19.0 - 20.0);     // both kept: the projectile is accreted
  const ErosionCount at_twelve = count_erosion(g, 12);
  EXPECT_DOUBLE_EQ(at_twelve.epsilon, 19.0);          // nothing big enough is left
}

TEST(ErosionCount, FragmentSizesListEveryComponentLargestFirstAndBouncedProjectilesApart) {
  // Target 0-14: a body of 10 (0-9) holding projectile 15, a piece of 3 (10-12) with projectile 16, and
  // two loose monomers (13, 14). Projectile monomers 17-18 bounced as a pair, 19 bounced alone, and 20
  // never arrived (unresolved: in neither list).
  ErosionGraph g = chain_graph(15, 6, false);
  for (int k = 0; k < 9; ++k) g.contacts.emplace_back(k, k + 1);
  g.contacts.insert(g.contacts.end(), {{9, 15}, {10, 11}, {11, 12}, {12, 16}, {17, 18}});
  g.unresolved.assign(g.n_monomers, 0);
  g.unresolved[20] = 1;
  const ErosionCount c = count_erosion(g, 10);
  EXPECT_EQ(c.target_fragment_sizes, (std::vector<std::size_t>{11, 4, 1, 1}));
  EXPECT_EQ(c.bounced_fragment_sizes, (std::vector<std::size_t>{2, 1}));
  EXPECT_EQ(c.bounced_projectile, 3u);
  EXPECT_EQ(c.unresolved_projectile, 1u);
}

const Material mat = silicate();

TargetBody compact_aggregate() {
  GeneratorOptions g;
  g.kind = "bam2";
  g.n = 400;
  g.seed = 5;
  const Sample s = generate(g, mat);
  return {s.position_m, std::nullopt};
}

TEST(ErosionPlacement, AggregateDirectionsAreIsotropicAndImpactParametersFollowTheRule) {
  const TargetBody target = compact_aggregate();
  const Extent extent = extent_of(target.position_m);
  const double d_eq = 2.0 * mat.radius_m - sphere_sphere_law(mat).delta0_m;
  for (const ImpactRule rule : {ImpactRule::sqrt_u, ImpactRule::cbrt_u}) {
    ProjectileOptions o;
    o.protocol = ErosionProtocol::aggregate;
    o.count = 100;
    o.speed_m_s = 3.0;
    o.injection_m = 20e-6;  // room for 100 monomers in the shell
    o.impact_rule = rule;
    Vec3 mean_direction = Vec3::Zero();
    double mean_z2 = 0.0;
    int inner = 0, middle = 0, total = 0;
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      o.seed = seed;
      const Projectiles p = place_projectiles(target, mat, o);
      for (std::size_t k = 0; k < p.direction.size(); ++k) {
        const Vec3& d = p.direction[k];
        mean_direction += d, mean_z2 += d.z() * d.z(), ++total;
        inner += p.impact_parameter[k] < 0.3, middle += p.impact_parameter[k] < 0.6;
        // Every line of flight meets a target monomer's sphere of radius d_eq.
        const Vec3 x0 = p.particles.position_m[p.first[k]];
        double closest = 1e300;
        for (const Vec3& m : target.position_m) {
          const Vec3 r = m - x0;
          closest = std::min(closest, (r - r.dot(d) * d).norm());
        }
        ASSERT_LT(closest, d_eq) << "projectile " << k << " of seed " << seed << " misses the target";
        // And it starts out of contact with the target, outside R_out, moving inwards.
        EXPECT_GT((x0 - extent.centre_m).norm(), extent.outer_radius_m + 2.0 * mat.radius_m);
        EXPECT_LT((x0 - extent.centre_m).dot(d), 0.0);
      }
    }
    // Isotropy: each component of the mean direction within 4 standard errors (1/sqrt(3 n)) of 0;
    // <d_z^2> = 1/3 with standard error sqrt(4/45 / n).
    const double n = total;
    for (int a = 0; a < 3; ++a) EXPECT_LT(std::fabs(mean_direction[a] / n), 4.0 / std::sqrt(3.0 * n));
    EXPECT_NEAR(mean_z2 / n, 1.0 / 3.0, 4.0 * std::sqrt(4.0 / 45.0 / n));
    // P(b < 0.3) / P(b < 0.6) is 1/4 for b = sqrt(u) and 1/8 for b = u^(1/3); rays this central always
    // hit a compact aggregate, so the hit test does not bias it. Binomial error on ~1000 draws: 0.014.
    const double ratio = static_cast<double>(inner) / middle;
    EXPECT_NEAR(ratio, rule == ImpactRule::sqrt_u ? 0.25 : 0.125, 0.05) << "inner " << inner << " middle " << middle;
  }
}

TEST(ErosionPlacement, CakeProjectilesStartAboveTheFootprintOutOfContact) {
  const Sample s = rbd_cake(mat, 600, 12e-6);
  const TargetBody cake{s.position_m, s.floor_y_m};
  double top = -1e300;
  Vec3 lo = s.position_m.front(), hi = lo;
  for (const Vec3& x : s.position_m) top = std::max(top, x.y()), lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  for (const ErosionProtocol protocol : {ErosionProtocol::cake_normal, ErosionProtocol::cake_random}) {
    ProjectileOptions o;
    o.protocol = protocol;
    o.count = 20;
    o.edge_margin_m = 2e-6;
    const Projectiles p = place_projectiles(cake, mat, o);
    ASSERT_EQ(p.particles.size(), 20u);
    for (std::size_t k = 0; k < p.particles.size(); ++k) {
      const Vec3& x = p.particles.position_m[k];
      for (const Vec3& m : s.position_m) ASSERT_GT((x - m).norm(), 2.0 * mat.radius_m);
      EXPECT_LT(p.particles.velocity_m_s[k].y(), 0.0);
      // Inside the lateral box of the walls.
      EXPECT_GE(x.x(), lo.x() - 1e-12);
      EXPECT_LE(x.x(), hi.x() + 1e-12);
      if (protocol == ErosionProtocol::cake_normal) {
        EXPECT_GE(x.x(), lo.x() + o.edge_margin_m);
        EXPECT_GT(x.y(), top + mat.radius_m);
        EXPECT_LT(x.y(), top + mat.radius_m + o.injection_m);
      } else {
        EXPECT_GT(std::fabs(p.direction[k].y()), o.min_vertical);
      }
    }
  }
}

StoppingRule short_rule(double max_duration_s) {
  StoppingRule rule;
  rule.max_duration_s = max_duration_s;
  rule.quiet_time_s = 2e-7;
  rule.check_every_s = 2e-8;
  return rule;
}

const EngineFactory reference_engines = [](const EngineConfig& c, Particles x) {
  return std::make_unique<reference::ReferenceEngine>(c, std::move(x));
};

TEST(ErosionRun, SlowMonomerSticksToACakeAndTheStoppingRuleEndsTheRun) {
  const ErosionRunInput in = falling_monomer(mat, 0.5);  // far below the accretion-erosion crossover: it sticks
  const StoppingRule rule = short_rule(2e-6);
  const ErosionRunResult r = run_erosion(in, reference_engines, rule);
  EXPECT_DOUBLE_EQ(r.count.epsilon, -1.0) << "eroded " << r.count.eroded_target << ", bounced " << r.count.bounced_projectile
                                          << ", fragments " << r.count.fragments;
  EXPECT_EQ(r.count.accreted_projectile, 1u);
  EXPECT_TRUE(r.stopped_by_rule) << "ran " << r.simulated_time_s << " s";
  EXPECT_LT(r.simulated_time_s, rule.max_duration_s);
}

// A piece that only a side wall holds is part of a cake's body, and counted apart: four target monomers,
// three on the floor (two in corners that span the box, the projectile sticks to the one in its middle)
// and one against the side wall of lowest x at twice their height, apart from them.
TEST(ErosionRun, AMonomerHeldByASideWallAloneIsInTheBodyAndCountedApart) {
  const double r = mat.radius_m;
  const TargetBody cake{{Vec3(0.0, r, 0.0), Vec3(6.0 * r, r, 6.0 * r), Vec3(6.0 * r, r, -6.0 * r), Vec3(-6.0 * r, 3.0 * r, 0.0)}, 0.0};
  ErosionRunInput in = monomer_dropped_on(mat, cake, cake.position_m[0], 0.1);  // below the sticking speed
  // The box's planes pass at zero compression; at the equilibrium overlap, the monomers rest in contact.
  const double delta0_m = sphere_wall_law(mat).delta0_m;
  for (std::size_t k = 0; k < 3; ++k) in.particles.position_m[k].y() -= delta0_m;
  in.particles.position_m[3].x() -= delta0_m;
  const ErosionRunResult run = run_erosion(in, reference_engines, short_rule(2e-6));
  EXPECT_DOUBLE_EQ(run.count.epsilon, -1.0);
  EXPECT_EQ(run.count.n_body, 5u);
  EXPECT_EQ(run.count.side_wall_held_target, 1u);
}

// Members of one launch end at different times (one by the stopping rule, one at a short maximum
// duration, one at a long one) and must each give what they give alone, to the bit.
TEST(ErosionRun, MembersOfALaunchGiveTheirOwnResults) {
  const std::vector<ErosionRunInput> inputs{falling_monomer(mat, 0.5), falling_monomer(mat, 2.0), falling_monomer(mat, 0.5)};
  const std::vector<StoppingRule> rules{short_rule(2e-6), short_rule(3e-7), short_rule(2e-6)};
  const std::vector<ErosionRunResult> together = run_erosion_launch(inputs, reference_engines, rules);
  ASSERT_EQ(together.size(), inputs.size());
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const ErosionRunResult alone = run_erosion(inputs[k], reference_engines, rules[k]);
    EXPECT_EQ(together[k].steps, alone.steps) << "member " << k;
    EXPECT_EQ(together[k].stopped_by_rule, alone.stopped_by_rule) << "member " << k;
    EXPECT_EQ(together[k].count.epsilon, alone.count.epsilon) << "member " << k;
    EXPECT_EQ(together[k].in_body, alone.in_body) << "member " << k;
    EXPECT_EQ(together[k].final_state.particles.position_m, alone.final_state.particles.position_m) << "member " << k;
    // Its own energy ledger: the reference sums each group's terms in the order it sums them alone.
    ASSERT_EQ(together[k].final_state.ledgers.size(), 1u);
    const auto mine = together[k].final_state.ledgers[0].channels(), own = alone.final_state.ledgers.at(0).channels();
    for (std::size_t c = 0; c < own.size(); ++c) EXPECT_EQ(mine[c].second, own[c].second) << "member " << k << ", " << own[c].first;
  }
  EXPECT_NE(together[0].final_state.ledgers[0].dissipated(), together[1].final_state.ledgers[0].dissipated());
  EXPECT_TRUE(together[0].stopped_by_rule);
  EXPECT_FALSE(together[1].stopped_by_rule);  // the short maximum duration ended it first
  EXPECT_LT(together[1].steps, together[0].steps);
  // Runs whose walls differ cannot share an engine.
  ErosionRunInput moved = falling_monomer(mat, 0.5);
  moved.config.walls.front().point_m.y() += mat.radius_m;
  EXPECT_FALSE(can_share_a_launch(inputs[0], moved));
  EXPECT_THROW(run_erosion_launch({inputs[0], moved}, reference_engines, {rules[0], rules[0]}), std::invalid_argument);
}

// A member whose projectile turns non-finite stops the launch with an error naming the member and the
// particle by its input index and role, not by its place in the launch's engine.
TEST(ErosionRun, ANonFiniteMemberIsNamedByItsInputParticle) {
  std::vector<ErosionRunInput> inputs{falling_monomer(mat, 0.5), falling_monomer(mat, 0.5)};
  const std::size_t projectile = inputs[1].projectile_first.front();
  inputs[1].particles.velocity_m_s[projectile].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    run_erosion_launch(inputs, reference_engines, {short_rule(3e-7), short_rule(3e-7)});
    FAIL() << "a NaN velocity went unnoticed";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("member 1 of the launch"), std::string::npos) << message;
    EXPECT_NE(message.find(fmt::format("particle {} (a monomer of projectile 0)", projectile)), std::string::npos) << message;
  }
}

// An engine that cannot allocate its storage stops the launch with its error; a launch of several
// members adds how many runs it holds and the members_per_launch that halves it, and keeps the bytes.
TEST(ErosionRun, ALaunchTooLargeForItsEngineSuggestsFewerMembers) {
  const EngineFactory full_device = [](const EngineConfig&, Particles p) -> std::unique_ptr<Engine> {
    throw EngineMemoryError(storage_failure_message("test", p.size(), 1000 * p.size(), "no memory left"), 1000 * p.size());
  };
  const std::vector<ErosionRunInput> four(4, falling_monomer(mat, 0.5));
  try {
    run_erosion_launch(four, full_device, std::vector<StoppingRule>(4, short_rule(3e-7)));
    FAIL() << "the engine's memory error was lost";
  } catch (const EngineMemoryError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(fmt::format("cannot hold {} particles", 4 * four[0].particles.size())), std::string::npos) << message;
    EXPECT_NE(message.find("this launch holds 4 runs; --members-per-launch 2 makes launches half as large"), std::string::npos) << message;
    EXPECT_EQ(e.bytes_asked, 4000 * four[0].particles.size());
  }
  try {
    run_erosion(four[0], full_device, short_rule(3e-7));
    FAIL() << "the engine's memory error was lost";
  } catch (const EngineMemoryError& e) {
    EXPECT_EQ(std::string(e.what()).find("this launch holds"), std::string::npos) << e.what();
  }
}

// A passivation sweep (two barrages, two runs, fragments frozen out): all runs at once give each
// run's own rows and final bodies.
TEST(ErosionRun, ASweepRunTogetherMatchesItsRunsAlone) {
  const Sweep sweep = load_sweep(std::string(DUSTAGG_TEST_DATA_DIR) + "/sweeps/launch_aggregate.toml");
  const std::vector<SweepRun> runs = sweep_runs(sweep);
  ASSERT_GE(runs.size(), 2u);
  const std::vector<ExperimentResult> together = run_experiments(sweep, runs, reference_engines);
  std::size_t frozen = 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const ExperimentResult alone = run_experiment(sweep, runs[k], reference_engines);
    ASSERT_EQ(together[k].barrages.size(), alone.barrages.size());
    for (std::size_t b = 0; b < alone.barrages.size(); ++b) {
      const BarrageResult &t = together[k].barrages[b], &a = alone.barrages[b];
      EXPECT_EQ(t.count.epsilon, a.count.epsilon) << runs[k].id << " barrage " << b + 1;
      EXPECT_EQ(t.count.fragments, a.count.fragments) << runs[k].id << " barrage " << b + 1;
      EXPECT_EQ(t.steps, a.steps) << runs[k].id << " barrage " << b + 1;
      EXPECT_EQ(t.frozen_monomers, a.frozen_monomers) << runs[k].id << " barrage " << b + 1;
      EXPECT_EQ(t.launch_size, runs.size());
      EXPECT_EQ(a.launch_size, 1u);
      frozen += t.frozen_monomers;
    }
    EXPECT_EQ(together[k].after.position_m, alone.after.position_m) << runs[k].id;
  }
  EXPECT_GT(frozen, 0u) << "the sweep should freeze fragments out, so that launches are rebuilt mid-run";
}

}  // namespace
}  // namespace dustagg
