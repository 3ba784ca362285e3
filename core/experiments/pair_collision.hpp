// Binary collisions of two monomers in the centre-of-mass frame (`dustagg pair`).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>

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

// Throws std::invalid_argument naming the problem (speed, offset, dt, material).
void validate(const PairCollisionSetup& setup);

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
  double duration_s = 0.0;
};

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
