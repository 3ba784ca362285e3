// An undamped, elastic two-grain oscillation: grains held together by adhesion, with the normal,
// rolling, sliding and twisting springs all loaded below their limits. Velocity Verlet is second
// order and symplectic for this conservative model: the total energy fluctuates without secular
// drift, and the fluctuation falls about 4x when dt is halved.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg {
namespace {

struct EnergyTrace {
  double initial_kinetic_J = 0.0;
  double max_deviation_J = 0.0;       // max |E(t) - E(0)|
  double early_mean_J = 0.0, late_mean_J = 0.0;  // mean of E(t) - E(0) over the first and last tenth
  EnergyLedger final_ledger;
};

EnergyTrace oscillate(double dt_fraction, double duration_s) {
  const Material mat = silicate();
  const CharacteristicScales scales = characteristic_scales(mat);
  const double d_eq = scales.equilibrium_distance_m;
  Particles p;
  // Relative normal speed 2 cm/s (bound: the pair would need 11 cm/s to separate), relative sliding
  // speed 5 cm/s, spins for rolling (about z) and twisting (about x, the contact normal).
  p.add(Vec3(0.5 * d_eq, 0, 0), Vec3(0.01, 0.025, 0), Vec3(1e5, 0, 5e4));
  p.add(Vec3(-0.5 * d_eq, 0, 0), Vec3(-0.01, -0.025, 0), Vec3(-1e5, 0, -3e4));
  EngineConfig config{mat, {DampingModel::none, true, true, true}, scales.dt_default_s * dt_fraction, 12, {}, {}};
  reference::ReferenceEngine engine(config, p);
  const double e0 = engine.energies().total();
  const auto steps = static_cast<std::int64_t>(std::llround(duration_s / config.dt_s));
  EnergyTrace trace;
  trace.initial_kinetic_J = engine.energies().kinetic();
  std::int64_t early = 0, late = 0;
  for (std::int64_t k = 1; k <= steps; ++k) {
    engine.step();
    const double deviation = engine.energies().total() - e0;
    trace.max_deviation_J = std::max(trace.max_deviation_J, std::fabs(deviation));
    if (k <= steps / 10) trace.early_mean_J += deviation, ++early;
    if (k > steps - steps / 10) trace.late_mean_J += deviation, ++late;
  }
  trace.early_mean_J /= early;
  trace.late_mean_J /= late;
  trace.final_ledger = engine.energies();
  return trace;
}

TEST(EnergyConservation, ElasticOscillationIsSecondOrderWithoutDrift) {
  const double duration = 1e4 * characteristic_scales(silicate()).dt_default_s;  // 10^4 default steps
  const EnergyTrace coarse = oscillate(1.0, duration);
  const EnergyTrace fine = oscillate(0.5, duration);
  // Elastic regime: nothing was clamped, nothing was made or broken.
  for (const EnergyTrace* t : {&coarse, &fine}) {
    EXPECT_EQ(t->final_ledger.dissipated(), 0.0);
    EXPECT_GT(t->final_ledger.elastic_sliding_J, 0.0);
    EXPECT_GT(t->final_ledger.elastic_rolling_J, 0.0);
    EXPECT_GT(t->final_ledger.elastic_twisting_J, 0.0);
    EXPECT_GT(t->final_ledger.kinetic_rotational_J, 0.0);
  }
  // Second order: halving dt divides the fluctuation by 4 (3..5 allows for the sampling of the peaks).
  const double ratio = coarse.max_deviation_J / fine.max_deviation_J;
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
  // No secular drift: the mean energy error at the end equals that at the start to a small part of
  // the fluctuation (a drift would grow the difference linearly with the number of steps).
  EXPECT_LT(std::fabs(coarse.late_mean_J - coarse.early_mean_J), 0.1 * coarse.max_deviation_J);
  // The fluctuation itself is what Verlet gives for the stiffest (sliding) mode at P_s/40,
  // (2 pi / 40)^2 / 8 = 0.3 % of the vibration energy: bound it by 1 % of the initial kinetic energy.
  EXPECT_LT(coarse.max_deviation_J, 1e-2 * coarse.initial_kinetic_J);
}

}  // namespace
}  // namespace dustagg
