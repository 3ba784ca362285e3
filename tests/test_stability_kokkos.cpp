// Hard cases on the Kokkos engines (docs/stability.md): a BAM2 aggregate hit by a 256-monomer
// projectile at 30 m/s, a compact aggregate at rest for 1e5 steps (slow, labelled) and 1e4 steps,
// and particles far outside the sample, against the reference.
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "erosion/placement.hpp"
#include "generators/generators.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

const Material mat = silicate();
const CharacteristicScales scales = characteristic_scales(mat);

std::unique_ptr<Engine> kokkos_engine(const EngineConfig& c, const Particles& p) { return make_kokkos_engine(kokkos_backends().back(), c, p); }

Sample generated(const std::string& kind, std::int64_t n, std::uint64_t seed) {
  GeneratorOptions g;
  g.kind = kind;
  g.n = n;
  g.seed = seed;
  return generate(g, mat);
}

Vec3 momentum(const Particles& p) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& v : p.velocity_m_s) sum += v;
  return sum;
}

// Steps of the at-rest test: 1e5 when DUSTAGG_LONG_STABILITY is set (the `slow` ctest), else 1e4.
int rest_steps() { return std::getenv("DUSTAGG_LONG_STABILITY") ? 100000 : 10000; }

TEST(StabilityKokkos, CompactAggregateAtRestStaysAtRest) {
  // A BAM2 aggregate as generated (every contact at d_eq, force-free), no damping to hide heating.
  const Sample s = generated("bam2", 300, 4);
  Particles p;
  for (const Vec3& x : s.position_m) p.add(x, Vec3::Zero());
  const auto engine = kokkos_engine({mat, {DampingModel::none, true, true, true}, scales.dt_default_s, 12, {}, {}}, p);
  const EnergyLedger start = engine->energies();
  const std::size_t contacts = engine->contact_count();
  const int steps = rest_steps();
  double fastest = 0.0;
  for (int k = 1; k <= steps; ++k) {
    engine->step();
    if (k % 1000 == 0)
      for (const Vec3& v : engine->particles().velocity_m_s) fastest = std::max(fastest, v.norm());
  }
  // Generated contacts sit at d_eq to 1e-9 r (generators.md): the residual forces are ~1e-9 of F_c,
  // so any motion stays far below the sticking velocity (0.1 m/s): 1e-5 m/s.
  EXPECT_LT(fastest, 1e-5) << steps << " steps";
  // No drift of the total: within 1e-3 of one contact's breaking energy.
  EXPECT_LT(std::fabs(engine->energies().total() - start.total()), 1e-3 * scales.breaking_energy_J) << steps << " steps";
  EXPECT_EQ(engine->contact_count(), contacts);  // none breaks, none forms
}

TEST(StabilityKokkos, Bam2AggregateHitByA256MonomerProjectileAt30MetresPerSecond) {
  const Sample target = generated("bam2", 2000, 6), projectile = generated("pca", 256, 9);
  const Extent et = extent_of(target.position_m), ep = extent_of(projectile.position_m);
  Particles p;
  for (const Vec3& x : target.position_m) p.add(x - et.centre_m, Vec3::Zero());
  const Vec3 offset(et.outer_radius_m + ep.outer_radius_m + 3.0 * mat.radius_m, 0.2 * et.outer_radius_m, 0.0);
  for (const Vec3& x : projectile.position_m) p.add(x - ep.centre_m + offset, Vec3(-30.0, 0, 0));
  const auto engine = kokkos_engine({mat, {}, scales.dt_default_s, 12, {}, {}}, p);
  const double initial = engine->energies().total();
  const Vec3 initial_momentum = momentum(engine->particles());
  const int steps = std::getenv("DUSTAGG_LONG_STABILITY") ? 15000 : 3000;  // 3 us: the whole impact; 0.6 us: its start
  std::size_t most_contacts = 0;
  for (int k = 0; k < steps; ++k) {
    engine->step();  // throws on NaN or contact-capacity overflow
    most_contacts = std::max(most_contacts, engine->contact_count());
  }
  const EnergyLedger e = engine->energies();
  EXPECT_TRUE(std::isfinite(e.total()));
  EXPECT_GT(e.dissipated(), 0.01 * initial) << "the projectile did not hit";
  // The ledger closes to the integrator's error (the pair residual at 30 m/s is ~1 %): 3 %.
  EXPECT_NEAR(e.total() / initial, 1.0, 3e-2);
  // Momentum: every force acts as +F and -F, so only round-off changes it.
  EXPECT_LT((momentum(engine->particles()) - initial_momentum).norm(), 1e-9 * initial_momentum.norm());
  std::printf("[ impact ] %zu monomers, up to %zu contacts, energy total/initial %.5f\n", p.size(), most_contacts, e.total() / initial);
}

TEST(StabilityKokkos, ParticlesFarOutsideTheSampleMatchTheReference) {
  // A small cake plus monomers a metre and a kilometre away: the hashed cell list (no bounded grid)
  // must neither fail nor pair them with the sample.
  GeneratorOptions g;
  g.kind = "rbd";
  g.n = 300;
  g.base_x_m = g.base_z_m = 8e-6;
  const Sample cake = generate(g, mat);
  Particles p;
  for (const Vec3& x : cake.position_m) p.add(x, Vec3::Zero());
  p.add(Vec3(1.0, 0.5, -0.25), Vec3(50.0, 0, 0));
  p.add(Vec3(-1e3, 2e3, 1e3), Vec3(0, -20.0, 0));
  p.add(Vec3(4e-6, 30e-6, 4e-6), Vec3(0, -15.0, 0));  // and one that hits the cake
  const EngineConfig c{mat, {}, scales.dt_default_s, 12, {}, {}};
  reference::ReferenceEngine oracle(c, p);
  const auto engine = kokkos_engine(c, p);
  for (int k = 0; k < 2000; ++k) oracle.step(), engine->step();
  double worst = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    worst = std::max(worst, (oracle.particles().position_m[i] - engine->particles().position_m[i]).norm() /
                                std::max(1.0, oracle.particles().position_m[i].norm()));
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(oracle.contact_count(), engine->contact_count());
}

}  // namespace
}  // namespace dustagg
