// Every Kokkos backend of this build against the reference engine (the oracle): the same trajectory
// for two-grain collisions, and the same contacts, positions and energies for a small cake hit by
// monomers. Tolerances (stated once, below) allow for round-off only: host backends sum in the
// reference's order and agree to the bit; a GPU may contract multiply-adds differently.
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <numeric>

#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

#include "effect_set.hpp"
#include "experiments/pair_collision.hpp"
#include "generators/generators.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"
#include "scene/scene.hpp"
#include "test_scenes.hpp"

namespace dustagg {
namespace {

constexpr double trajectory_tolerance = 1e-12;  // two grains, relative, per step
constexpr double position_tolerance_r = 1e-9;   // cake: positions in units of the monomer radius
constexpr double energy_tolerance = 1e-9;       // cake: each channel, relative to the total energy

double relative_difference(const Vec3& a, const Vec3& b, double scale) { return (a - b).norm() / std::max(a.norm(), scale); }

class Equivalence : public ::testing::TestWithParam<std::string> {};

TEST_P(Equivalence, TwoGrainCollisionsFollowTheReferenceStepByStep) {
  // Every instantiated effect set (kernels/effect_set.hpp), head-on at 1 m/s and off-centre at 5 m/s.
  const Material mat = silicate();
  struct Case {
    double speed, offset;
  };
  const Effects effect_sets[] = {{DampingModel::viscoelastic, true, true, true}, {DampingModel::constant, true, true, true},
                                 {DampingModel::none, true, true, true}, {DampingModel::viscoelastic, false, false, false},
                                 {DampingModel::none, false, false, false}};
  for (const Effects& effects : effect_sets)
    for (const Case c : {Case{1.0, 0.0}, Case{5.0, 0.5}}) {
      PairCollisionSetup setup;
      setup.engine.material = mat;
      setup.engine.effects = effects;
      setup.engine.dt_s = characteristic_scales(mat).dt_default_s;
      setup.speed_m_s = c.speed;
      setup.offset = c.offset;
      const Particles start = pair_collision_particles(setup);
      reference::ReferenceEngine oracle(setup.engine, start);
      const auto engine = make_kokkos_engine(GetParam(), setup.engine, start);
      double worst = 0.0;
      for (int step = 0; step < 200; ++step) {
        oracle.step();
        engine->step();
        const Particles &a = oracle.particles(), &b = engine->particles();
        for (std::size_t p = 0; p < 2; ++p) {
          worst = std::max(worst, relative_difference(a.position_m[p], b.position_m[p], mat.radius_m));
          worst = std::max(worst, relative_difference(a.velocity_m_s[p], b.velocity_m_s[p], c.speed));
          worst = std::max(worst, relative_difference(a.angular_velocity_rad_s[p], b.angular_velocity_rad_s[p],
                                                      c.speed / mat.radius_m));
        }
        ASSERT_EQ(oracle.contacts().size(), engine->contacts().size()) << "step " << step;
      }
      EXPECT_LT(worst, trajectory_tolerance) << GetParam() << " at " << c.speed << " m/s, offset " << c.offset
                                             << ", damping " << static_cast<int>(effects.damping) << ", tangential "
                                             << effects.rolling;
    }
}

TEST_P(Equivalence, WallImpactsFollowTheReferenceStepByStep) {
  // A spinning monomer hitting a floor at 45 degrees, 2 m/s: wall rolling, sliding and twisting. And
  // one falling straight down from 1.02 skins above the floor: the Kokkos engine's walls act only on the
  // particles listed near them at the last search (kernels/wall_forces.hpp), and this one is listed only
  // by the search made when it has fallen a skin, some ten steps before it touches (sooner than the
  // next locality sort, which lists anew too).
  const Material mat = silicate();
  const Effects effect_sets[] = {{DampingModel::viscoelastic, true, true, true}, {DampingModel::none, false, false, false}};
  for (const double gap_skins : {0.0, 1.02})
    for (const Effects& effects : effect_sets) {
      const EngineConfig config{mat, effects, characteristic_scales(mat).dt_default_s, 12,
                                {Wall{Vec3::Zero(), Vec3::UnitY(), 1e300}}, {}};
      const double skin_m = config.numerics.skin_radii * mat.radius_m;
      Particles start;
      const Vec3 velocity_m_s = gap_skins > 0.0 ? Vec3(0.0, -2.0, 0.0) : Vec3(std::sqrt(2.0), -std::sqrt(2.0), 0.0);
      start.add(Vec3(0, mat.radius_m + gap_skins * skin_m, 0), velocity_m_s, Vec3(0, 2.0, 1.0) / mat.radius_m);
      reference::ReferenceEngine oracle(config, start);
      const auto engine = make_kokkos_engine(GetParam(), config, start);
      double worst = 0.0;
      int steps_in_contact = 0;
      for (int step = 0; step < (gap_skins > 0.0 ? 800 : 400); ++step) {
        oracle.step();
        engine->step();
        const Particles &a = oracle.particles(), &b = engine->particles();
        worst = std::max(worst, relative_difference(a.position_m[0], b.position_m[0], mat.radius_m));
        worst = std::max(worst, relative_difference(a.velocity_m_s[0], b.velocity_m_s[0], 2.0));
        worst = std::max(worst, relative_difference(a.angular_velocity_rad_s[0], b.angular_velocity_rad_s[0], 2.0 / mat.radius_m));
        steps_in_contact += oracle.observe().wall_bits[0] != 0;
      }
      EXPECT_LT(worst, trajectory_tolerance) << GetParam() << ", tangential " << effects.rolling << ", gap " << gap_skins;
      EXPECT_GT(steps_in_contact, 10) << "the monomer did not meet the floor (gap " << gap_skins << " skins; a bounce lasts some 25 steps)";
    }
}

TEST_P(Equivalence, ADimerInACornerFollowsTheReferenceToTheBit) {
  // Two stuck monomers driven into the edge between a floor and a side wall, spinning: each then touches
  // both walls and its partner, where the order of the sums shows in the last bits. Both engines add the
  // walls one by one, in wall order, to the contacts' sum (the Kokkos engine's gather, then its wall
  // pass); an engine that added the walls' own sum instead fails here from the second step.
  if (GetParam() != "kokkos-serial" && GetParam() != "kokkos-openmp") GTEST_SKIP() << "a GPU may contract multiply-adds";
  const Material mat = silicate();
  const double r = mat.radius_m;
  const EngineConfig config{mat, {DampingModel::viscoelastic, true, true, true}, characteristic_scales(mat).dt_default_s, 12,
                            {Wall{Vec3::Zero(), Vec3::UnitY(), 1e300}, Wall{Vec3::Zero(), Vec3::UnitX(), 1e300}}, {}};
  Particles start;
  const Vec3 into_the_edge_m_s(-0.05, -0.05, 0.01), spin_rad_s = Vec3(0.02, -0.01, 0.03) / r;
  start.add(Vec3(r, r, 0.0), into_the_edge_m_s, spin_rad_s);
  start.add(Vec3(r, r, 2.0 * r - 1.4e-10), into_the_edge_m_s, spin_rad_s);
  reference::ReferenceEngine oracle(config, start);
  const auto engine = make_kokkos_engine(GetParam(), config, start);
  int steps_on_both_walls = 0;
  for (int step = 1; step <= 400; ++step) {
    oracle.step(), engine->step();
    const Particles &a = oracle.particles(), &b = engine->particles();
    for (std::size_t p = 0; p < a.size(); ++p)
      ASSERT_TRUE(a.position_m[p] == b.position_m[p] && a.velocity_m_s[p] == b.velocity_m_s[p] &&
                  a.angular_velocity_rad_s[p] == b.angular_velocity_rad_s[p])
          << "particle " << p << " at step " << step;
    const std::vector<int> bits = oracle.observe().wall_bits;
    steps_on_both_walls += bits[0] == 3 && bits[1] == 3;
  }
  EXPECT_GT(oracle.contacts().size(), 0u) << "the dimer came apart";
  EXPECT_GT(steps_on_both_walls, 100) << "the monomers did not stay on both walls";
}

// Every set of the list is accepted (the dispatch instantiates each of them).
template <class... Sets>
void expect_accepted(EffectSetList<Sets...>, const std::string& backend, EngineConfig config, const Particles& start) {
  const auto expect_one = [&](const Effects& fx, const std::string& set) {
    config.effects = fx;
    EXPECT_NO_THROW(make_kokkos_engine(backend, config, start)) << set;
  };
  (expect_one({Sets::damping, Sets::rolling, Sets::sliding, Sets::twisting}, Sets::describe()), ...);
}

TEST_P(Equivalence, UnsupportedEffectCombinationsAreRefusedWithTheList) {
  const Material mat = silicate();
  PairCollisionSetup setup;
  setup.engine = {mat, {DampingModel::constant, false, false, false}, characteristic_scales(mat).dt_default_s, 12, {}, {}};
  const Particles start = pair_collision_particles(setup);
  expect_accepted(SupportedEffectSets{}, GetParam(), setup.engine, start);
  for (const Effects fx : {Effects{DampingModel::constant, false, false, false}, Effects{DampingModel::viscoelastic, true, false, true}}) {
    setup.engine.effects = fx;
    try {
      make_kokkos_engine(GetParam(), setup.engine, start);
      FAIL() << "an effect set that is not compiled in was accepted";
    } catch (const std::invalid_argument& e) {
      // The list is the one the dispatch instantiates (kernels/effect_set.hpp's SupportedEffectSets).
      EXPECT_NE(std::string(e.what()).find("supported: " + supported_effect_sets()), std::string::npos) << e.what();
    }
  }
}

std::vector<std::pair<int, int>> pairs_of(const std::vector<ContactSnapshot>& contacts) {
  std::vector<std::pair<int, int>> out;
  for (const ContactSnapshot& c : contacts) out.emplace_back(c.i, c.j);
  return out;
}

TEST_P(Equivalence, BombardedCakeHasTheSameContactsPositionsAndEnergies) {
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  ASSERT_EQ(cake.walls.size(), 5u);  // floor and four sides
  EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  const Particles& start = cake.particles;
  reference::ReferenceEngine oracle(config, start);
  const auto engine = make_kokkos_engine(GetParam(), config, start);
  const int first_projectile = static_cast<int>(start.size()) - 10;
  std::size_t most_contacts = 0, projectile_contacts = 0;
  // Each engine's running peak compression must be the largest of its evaluations' (0 at the least).
  double oracle_largest = std::max(0.0, oracle.max_compression_m()), engine_largest = std::max(0.0, engine->max_compression_m());
  for (int step = 1; step <= 2000; ++step) {
    oracle.step();
    engine->step();
    oracle_largest = std::max(oracle_largest, oracle.max_compression_m());
    engine_largest = std::max(engine_largest, engine->max_compression_m());
    if (step % 50 != 0) continue;
    const auto expected = pairs_of(oracle.contacts());
    ASSERT_EQ(expected, pairs_of(engine->contacts())) << "contact sets differ at step " << step;
    most_contacts = std::max(most_contacts, expected.size());
    for (const auto& [i, j] : expected) projectile_contacts += j >= first_projectile;
    const Particles &a = oracle.particles(), &b = engine->particles();
    double worst = 0.0;
    for (std::size_t p = 0; p < a.size(); ++p) worst = std::max(worst, (a.position_m[p] - b.position_m[p]).norm());
    ASSERT_LT(worst, position_tolerance_r * mat.radius_m) << "step " << step;
    // The largest compression: that of the snapshot in each engine, and a difference of positions
    // between them (the same tolerance).
    for (const Engine* e : {static_cast<const Engine*>(&oracle), static_cast<const Engine*>(engine.get())}) {
      double snapshot_largest = -std::numeric_limits<double>::infinity();
      for (const ContactSnapshot& c : e->contacts()) snapshot_largest = std::max(snapshot_largest, c.compression_m);
      ASSERT_EQ(snapshot_largest, e->max_compression_m()) << e->name() << " at step " << step;
    }
    ASSERT_NEAR(oracle.max_compression_m(), engine->max_compression_m(), position_tolerance_r * mat.radius_m) << "step " << step;
    const EnergyLedger ea = oracle.energies(), eb = engine->energies();
    const double scale = std::fabs(ea.total());
    const auto ca = ea.channels(), cb = eb.channels();
    for (std::size_t k = 0; k < ca.size(); ++k)
      ASSERT_LE(std::fabs(ca[k].second - cb[k].second), energy_tolerance * scale) << ca[k].first << " at step " << step;
  }
  EXPECT_EQ(oracle.peak_compression_m(), oracle_largest);
  EXPECT_EQ(engine->peak_compression_m(), engine_largest) << engine->name();
  EXPECT_NEAR(oracle.peak_compression_m(), engine->peak_compression_m(), position_tolerance_r * mat.radius_m);
  // The run did what it is meant to test: the projectiles hit and made contacts.
  EXPECT_GT(projectile_contacts, 0u);
  std::printf("[ compared ] %s vs reference: %zu monomers, up to %zu contacts\n", GetParam().c_str(), start.size(), most_contacts);
}

TEST_P(Equivalence, HostBackendsReproduceTheReferenceToTheBit) {
  // On the host the geometry pass and the force kernel evaluate batches of contacts in SIMD lanes
  // (where the compiler has them), a batch falling back to one contact at a time when a spring slips;
  // every lane does the scalar operations in the scalar order and the gather sums in the reference's
  // order, so positions and velocities stay equal to the bit through the bombardment, for every
  // supported effect set. (The energy sums are not compared here: the engines store their contacts in
  // different orders.)
  if (GetParam() != "kokkos-serial" && GetParam() != "kokkos-openmp") GTEST_SKIP() << "a GPU may contract multiply-adds";
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  const Effects effect_sets[] = {{DampingModel::viscoelastic, true, true, true},
                                 {DampingModel::constant, true, true, true},
                                 {DampingModel::none, true, true, true},
                                 {DampingModel::viscoelastic, false, false, false},
                                 {DampingModel::none, false, false, false}};
  // The cake in its walls with every effect set, and without walls (where the scalar corrector gathers
  // the contacts' loads itself, kernels/gather.hpp) with the full model.
  std::vector<std::pair<Effects, std::vector<Wall>>> runs;
  for (const Effects& effects : effect_sets) runs.emplace_back(effects, cake.walls);
  runs.emplace_back(effect_sets[0], std::vector<Wall>{});
  for (const auto& [effects, walls] : runs) {
    const EngineConfig config{mat, effects, characteristic_scales(mat).dt_default_s, 12, walls, {}};
    reference::ReferenceEngine oracle(config, cake.particles);
    const auto engine = make_kokkos_engine(GetParam(), config, cake.particles);
    const int steps = effects.rolling ? 600 : 200;  // the full model: long enough for springs to slip
    for (int step = 1; step <= steps; ++step) {
      oracle.step(), engine->step();
      if (step % 50 != 0) continue;
      const Particles &a = oracle.particles(), &b = engine->particles();
      std::size_t differing = 0;
      for (std::size_t p = 0; p < a.size(); ++p)
        differing += a.position_m[p] != b.position_m[p] || a.velocity_m_s[p] != b.velocity_m_s[p] ||
                     a.angular_velocity_rad_s[p] != b.angular_velocity_rad_s[p];
      ASSERT_EQ(differing, 0u) << "step " << step << ", damping " << int(effects.damping) << ", tangential " << effects.rolling
                               << ", " << walls.size() << " walls";
    }
    // The impacts made springs slip, so batches also took the per-contact path.
    if (effects.rolling) {
      EXPECT_GT(oracle.energies().dissipated_sliding_J + oracle.energies().dissipated_rolling_J, 0.0);
    }
  }
}

TEST_P(Equivalence, AtomicAccumulationAgreesWithTheReferenceToRoundOff) {
  // bench/kernels compares atomics with the ordered gather; the atomics change only the order of the
  // sums, so the bombarded cake stays within the cake tolerances for 500 steps.
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  reference::ReferenceEngine oracle(config, cake.particles);
  config.numerics.atomic_accumulation = true;
  const auto engine = make_kokkos_engine(GetParam(), config, cake.particles);
  for (int step = 0; step < 500; ++step) oracle.step(), engine->step();
  ASSERT_EQ(pairs_of(oracle.contacts()), pairs_of(engine->contacts()));
  double worst = 0.0;
  for (std::size_t p = 0; p < cake.particles.size(); ++p)
    worst = std::max(worst, (oracle.particles().position_m[p] - engine->particles().position_m[p]).norm());
  EXPECT_LT(worst, position_tolerance_r * mat.radius_m);
}

TEST_P(Equivalence, GroupedMembersInOneEngineFollowTheirOwnRunsToTheBit) {
  // Two bombarded cakes laid over each other in the same walls, in groups 0 and 1 (the second with
  // slower projectiles): each must follow its own run exactly, in both engines, and keep its own energy
  // ledger (to round-off: the grouped engine sums in another storage order), which a restored engine
  // continues to the bit. Were the groups to touch, monomers at the same place would meet at zero distance.
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  Particles slower = cake.particles;
  for (Vec3& v : slower.velocity_m_s) v *= 0.5;
  EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  Particles both = cake.particles;
  for (std::size_t p = 0; p < slower.size(); ++p) both.add(slower.position_m[p], slower.velocity_m_s[p]);
  EngineConfig grouped = config;
  grouped.particle_group.assign(both.size(), 1);
  std::fill(grouped.particle_group.begin(), grouped.particle_group.begin() + cake.particles.size(), 0);
  using Factory = std::function<std::unique_ptr<Engine>(const EngineConfig&, const Particles&)>;
  const Factory reference_factory = [](const EngineConfig& c, const Particles& p) {
    return std::unique_ptr<Engine>(new reference::ReferenceEngine(c, p));
  };
  const Factory kokkos_factory = [](const EngineConfig& c, const Particles& p) { return make_kokkos_engine(GetParam(), c, p); };
  for (const Factory& make : {reference_factory, kokkos_factory}) {
    const auto alone_a = make(config, cake.particles), alone_b = make(config, slower);
    const auto together = make(grouped, both);
    for (int step = 0; step < 300; ++step) alone_a->step(), alone_b->step(), together->step();
    const std::size_t n = cake.particles.size();
    std::size_t differing = 0;
    for (std::size_t p = 0; p < n; ++p) {
      differing += together->particles().position_m[p] != alone_a->particles().position_m[p];
      differing += together->particles().position_m[n + p] != alone_b->particles().position_m[p];
      differing += together->particles().angular_velocity_rad_s[n + p] != alone_b->particles().angular_velocity_rad_s[p];
    }
    EXPECT_EQ(differing, 0u) << together->name();
    EXPECT_EQ(together->contact_count(), alone_a->contact_count() + alone_b->contact_count()) << together->name();
    const std::vector<EnergyLedger> groups = together->group_energies();
    ASSERT_EQ(groups.size(), 2u);
    for (const auto& [group, alone] : {std::pair{0, alone_a.get()}, std::pair{1, alone_b.get()}}) {
      const auto mine = groups[group].channels(), own = alone->energies().channels();
      const double scale = std::fabs(alone->energies().total());
      for (std::size_t k = 0; k < own.size(); ++k)
        EXPECT_LE(std::fabs(mine[k].second - own[k].second), energy_tolerance * scale)
            << together->name() << ": group " << group << ", " << own[k].first;
    }
    // (The slower projectiles dissipate less: the groups' ledgers are not one ledger shared.)
    EXPECT_LT(groups[1].dissipated(), 0.9 * groups[0].dissipated()) << together->name();
    EXPECT_NEAR(together->energies().total(), groups[0].total() + groups[1].total(), 1e-12 * std::fabs(groups[0].total()));
    const auto restored = make(grouped, both);
    restored->restore(together->state());
    for (int step = 0; step < 20; ++step) together->step(), restored->step();
    // To the bit on host backends; a GPU adds the groups' sums with atomics, in an order that changes
    // from run to run: to round-off there.
    const bool atomic_sums = together->name() == "kokkos-cuda" || together->name() == "kokkos-hip";
    const std::vector<EnergyLedger> continued = together->group_energies(), again = restored->group_energies();
    for (std::size_t g = 0; g < 2; ++g)
      for (std::size_t k = 0; k < continued[g].channels().size(); ++k) {
        const double a = again[g].channels()[k].second, b = continued[g].channels()[k].second;
        if (atomic_sums) EXPECT_LE(std::fabs(a - b), energy_tolerance * std::fabs(continued[g].total())) << together->name() << ": group " << g;
        else EXPECT_EQ(a, b) << together->name() << ": group " << g << ", " << continued[g].channels()[k].first;
      }
  }
  // Without the groups the two cakes overlap monomer on monomer: the engine must see them.
  bool interacted = false;
  try {
    reference::ReferenceEngine mixed(config, both);
    interacted = mixed.contact_count() > reference::ReferenceEngine(config, cake.particles).contact_count() * 2;
  } catch (const std::exception&) {
    interacted = true;  // more contacts than a monomer can hold
  }
  EXPECT_TRUE(interacted);
}

TEST_P(Equivalence, EnergiesBookedSeveralStepsLateAreTheEnergiesBookedAtOnce) {
  // The passes' energy sums wait in the ledger's slots and are booked together when the slots fill or
  // the ledgers are read (kernels/energy_channels.hpp): an engine read after every step books each
  // step's two passes (pair forces, walls) at once, one read at the end books them four steps at a time;
  // the same additions in the same order, so the same bits, with one group and with two. A GPU adds
  // several groups' sums with atomics in an order that changes from run to run: to round-off there.
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  const EngineConfig one{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  Particles both = cake.particles;
  for (std::size_t p = 0; p < cake.particles.size(); ++p) both.add(cake.particles.position_m[p], 0.5 * cake.particles.velocity_m_s[p]);
  EngineConfig two = one;
  two.particle_group.assign(both.size(), 1);
  std::fill(two.particle_group.begin(), two.particle_group.begin() + cake.particles.size(), 0);
  for (const auto& [config, particles] : {std::pair{one, cake.particles}, std::pair{two, both}}) {
    const auto read_often = make_kokkos_engine(GetParam(), config, particles);
    const auto read_once = make_kokkos_engine(GetParam(), config, particles);
    for (int step = 0; step < 300; ++step) {
      read_often->step(), read_once->step();
      ASSERT_EQ(read_often->group_energies().size(), config.particle_group.empty() ? 1u : 2u);
    }
    const bool atomic_sums = !config.particle_group.empty() && (GetParam() == "kokkos-cuda" || GetParam() == "kokkos-hip");
    const std::vector<EnergyLedger> often = read_often->group_energies(), once = read_once->group_energies();
    for (std::size_t g = 0; g < often.size(); ++g) {
      EXPECT_NE(once[g].dissipated_contact_J, 0.0) << "group " << g << ": no contact made or broken";
      const auto a = often[g].channels(), b = once[g].channels();
      for (std::size_t k = 0; k < a.size(); ++k) {
        if (atomic_sums) EXPECT_LE(std::fabs(a[k].second - b[k].second), energy_tolerance * std::fabs(often[g].total())) << a[k].first;
        else EXPECT_EQ(a[k].second, b[k].second) << "group " << g << ", " << a[k].first;
      }
    }
  }
}

TEST_P(Equivalence, RemovedParticlesLeaveAnEngineThatGoesOnAsOneRestoredWithoutThem) {
  // Two bombarded cakes in groups 0 and 1 (as above), 120 steps (Morton-sorted twice); then the first
  // cake and every monomer of the second touching nothing (a fragment of one) leave the engine, so that
  // every particle that stays is renumbered. The engine goes on to the bit as an engine restored from the
  // selected state (energies to round-off: the two store their particles in other orders), and follows
  // the reference doing the same removal.
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  const std::size_t n = cake.particles.size();
  Particles both = cake.particles;
  for (std::size_t p = 0; p < n; ++p) both.add(cake.particles.position_m[p], 0.5 * cake.particles.velocity_m_s[p]);
  EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  config.particle_group.assign(both.size(), 1);
  std::fill(config.particle_group.begin(), config.particle_group.begin() + n, 0);
  const auto engine = make_kokkos_engine(GetParam(), config, both);
  reference::ReferenceEngine oracle(config, both);
  for (int k = 0; k < 120; ++k) engine->step(), oracle.step();
  const EngineState before = engine->state();
  const std::size_t walls = cake.walls.size();
  std::vector<char> touches(both.size(), 0), keep(both.size(), 0);
  for (const ContactRecord& c : before.contacts) touches[c.i] = touches[c.j] = 1;
  for (std::size_t p = 0; p < both.size(); ++p)
    for (std::size_t w = 0; w < walls; ++w) touches[p] = touches[p] || before.wall_contacts[p * walls + w].active;
  for (std::size_t p = n; p < both.size(); ++p) keep[p] = touches[p];
  ASSERT_GT(std::count(keep.begin() + n, keep.end(), 0), 0) << "no free monomer in the second cake: the test removes only whole groups";
  // A removal that would cut contacts is refused, and leaves the engine as it was.
  std::vector<char> cutting(both.size(), 1);
  cutting[before.contacts.front().i] = 0;
  for (Engine* e : {static_cast<Engine*>(engine.get()), static_cast<Engine*>(&oracle)}) {
    try {
      e->remove_particles(cutting);
      ADD_FAILURE() << e->name() << ": a removal cutting a contact was accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find("contacts join"), std::string::npos) << error.what();
    }
    EXPECT_THROW(e->remove_particles(std::vector<char>(3, 1)), std::invalid_argument) << e->name();
    EXPECT_EQ(e->particles().size(), both.size()) << e->name();
  }
  engine->remove_particles(keep);
  oracle.remove_particles(keep);
  const EngineState selected = select_particles(before, keep, walls);
  EngineConfig kept_config = config;
  kept_config.particle_group.assign(selected.particles.size(), 1);  // what stays is of the second cake
  ASSERT_EQ(engine->particles().size(), selected.particles.size());
  const auto restored = make_kokkos_engine(GetParam(), kept_config, selected.particles);
  restored->restore(selected);
  for (int k = 0; k < 90; ++k) engine->step(), restored->step(), oracle.step();  // past the sorts at 150 and 200
  EXPECT_EQ(engine->particles().position_m, restored->particles().position_m);
  EXPECT_EQ(engine->particles().angular_velocity_rad_s, restored->particles().angular_velocity_rad_s);
  EXPECT_EQ(engine->contact_count(), restored->contact_count());
  const auto a = engine->energies().channels(), b = restored->energies().channels(), c = oracle.energies().channels();
  const double scale = std::fabs(oracle.energies().total());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LE(std::fabs(a[k].second - b[k].second), energy_tolerance * scale) << a[k].first;
    EXPECT_LE(std::fabs(a[k].second - c[k].second), energy_tolerance * scale) << a[k].first;
  }
  double worst = 0.0;
  for (std::size_t p = 0; p < selected.particles.size(); ++p)
    worst = std::max(worst, (engine->particles().position_m[p] - oracle.particles().position_m[p]).norm());
  EXPECT_LT(worst, position_tolerance_r * mat.radius_m);
  EXPECT_EQ(engine->contacts().size(), oracle.contacts().size());
}

TEST_P(Equivalence, AStateRestoresInTheStorageOrderItWasSavedInAndABadOrderIsRefused) {
  // 120 steps of a bombarded cake: sorted at steps 50 and 100, so the state's storage order is a
  // Morton order, not the original one. A second engine restored from it continues to the bit, energies
  // included (their sums run in storage order).
  const Material mat = silicate();
  const Ensemble cake = bombarded_cake(mat);
  const EngineConfig config{mat, {}, characteristic_scales(mat).dt_default_s, 12, cake.walls, {}};
  const auto saved = make_kokkos_engine(GetParam(), config, cake.particles);
  for (int k = 0; k < 120; ++k) saved->step();
  const EngineState state = saved->state();
  std::vector<std::int64_t> original(state.storage_order.size());
  std::iota(original.begin(), original.end(), 0);
  ASSERT_NE(state.storage_order, original) << "no locality sort reordered the particles: the test tests nothing";
  const auto restored = make_kokkos_engine(GetParam(), config, cake.particles);
  restored->restore(state);
  EXPECT_EQ(restored->state().storage_order, state.storage_order);
  for (int k = 0; k < 30; ++k) saved->step(), restored->step();
  EXPECT_EQ(restored->particles().position_m, saved->particles().position_m);
  for (std::size_t c = 0; c < saved->energies().channels().size(); ++c)
    EXPECT_EQ(restored->energies().channels()[c].second, saved->energies().channels()[c].second) << saved->energies().channels()[c].first;
  EngineState bad = state;
  bad.storage_order[1] = bad.storage_order[0];
  try {
    restored->restore(bad);
    FAIL() << "a storage order with a particle twice was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a permutation"), std::string::npos) << e.what();
  }
}

TEST_P(Equivalence, CapacityOverflowAndNonFiniteStatesAreReportedLikeTheReference) {
  const Material mat = silicate();
  Particles crowded;
  crowded.add(Vec3::Zero(), Vec3::Zero());
  for (int k = 0; k < 3; ++k) {
    Vec3 direction = Vec3::Zero();
    direction[k] = 1.0;
    crowded.add(1.9 * mat.radius_m * direction, Vec3::Zero());
  }
  const EngineConfig tight{mat, {}, characteristic_scales(mat).dt_default_s, 2, {}, {}};
  try {
    make_kokkos_engine(GetParam(), tight, crowded);
    FAIL() << "three contacts on particle 0 exceeded a capacity of two without an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particle 0"), std::string::npos) << e.what();
  }
  PairCollisionSetup setup;
  setup.engine = {mat, {}, characteristic_scales(mat).dt_default_s, 12, {}, {}};
  Particles broken = pair_collision_particles(setup);
  broken.velocity_m_s[1].x() = std::numeric_limits<double>::quiet_NaN();
  const auto engine = make_kokkos_engine(GetParam(), setup.engine, broken);
  try {
    engine->step();
    FAIL() << "a NaN velocity went unnoticed";
  } catch (const NonFiniteState& e) {
    EXPECT_EQ(e.particle, 1u);
    EXPECT_EQ(e.step, 1);  // the state after the first step, as the reference reports it
  }
}

std::vector<std::string> backends_under_test() {
  const std::vector<std::string> names = kokkos_backends();
  std::printf("[ backends ] compared with reference: ");
  for (const std::string& n : names) std::printf("%s ", n.c_str());
  std::printf("\n");
  return names;
}

INSTANTIATE_TEST_SUITE_P(Backends, Equivalence, ::testing::ValuesIn(backends_under_test()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

}  // namespace
}  // namespace dustagg
