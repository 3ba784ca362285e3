// Binary collisions of two monomers in the centre-of-mass frame (`dustagg pair`).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine.hpp"

namespace dustagg {

using EngineFactory = std::function<std::unique_ptr<Engine>(const EngineConfig&, Particles)>;
// Called after the initial state and after every step; may be empty.
using StepObserver = std::function<void(const Engine&)>;

struct PairCollisionSetup {
  EngineConfig engine;      // material, effects, dt
  double speed_m_s = 1.0;   // relative speed of approach
  double offset = 0.0;      // impact parameter in units of the contact distance 2r, in [0, 1)
  // Longest simulated time; 0 picks 2000 normal oscillation periods T_n.
  double max_duration_s = 0.0;
};

// Throws std::invalid_argument naming the problem (speed, offset, dt, material). The speed may close at
// most a tenth of a radius per step (speed * dt <= 0.1 r): faster grains interpenetrate deeply within one
// step, far outside JKR's small-compression range, or pass through each other.
void validate(const PairCollisionSetup& setup);

// The highest approach speed the engine's step resolves (m/s).
double highest_resolved_speed_m_s(const EngineConfig& engine);

// The two monomers, just out of contact, approaching along x with impact parameter offset * 2r.
Particles pair_collision_particles(const PairCollisionSetup& setup);

struct PairCollisionResult {
  bool stuck = false;                           // contact intact at the end
  bool settled = false;                         // stuck and its normal vibration died down
  std::optional<double> restitution;            // |v_rel,out| / v_rel,in, after separation
  std::optional<double> contact_duration_s;     // from contact creation to breaking
  std::array<double, 2> angular_speed_out_rad_s{};
  double peak_compression_m = 0.0;
  double initial_energy_J = 0.0;
  EnergyLedger energy;                          // at the end
  std::int64_t steps = 0;
  std::int64_t steps_in_contact = 0;
  double duration_s = 0.0;
};

// What makes a collision under-resolved, reported beside its result (not refused): fewer than
// min_steps_in_contact steps in contact, or an energy balance off by more than max_energy_residual of the
// initial energy. At the default dt a head-on collision has 27 steps in contact and a residual of 0.5 %
// at 1 m/s, 12 steps and 2 % at 60 m/s (the paper's fastest), 9 steps and 5 % at 500 m/s.
inline constexpr std::int64_t min_steps_in_contact = 10;
inline constexpr double max_energy_residual = 0.05;
double energy_residual(const PairCollisionResult& r);  // (E_end - E_start) / |E_start|
std::vector<std::string> resolution_warnings(const PairCollisionResult& r);

// Runs until the grains separate, or stick and settle (normal vibration energy below 1e-3 E_break
// after at least 10 T_n in contact), or max_duration_s passes.
PairCollisionResult run_pair_collision(const PairCollisionSetup& setup, const EngineFactory& make_engine,
                                       const StepObserver& observe = {});

struct StickingVelocity {
  double highest_sticking_m_s;   // lower end of the final bracket
  double lowest_bouncing_m_s;    // upper end
};

// Brackets the speed below which the pair sticks, by doubling then bisection, until the bracket is
// narrower than relative_width of its upper end. setup.speed_m_s is ignored.
StickingVelocity find_sticking_velocity(PairCollisionSetup setup, const EngineFactory& make_engine,
                                        double relative_width = 1e-3);

}  // namespace dustagg
