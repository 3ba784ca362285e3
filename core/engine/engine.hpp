// What every engine (the serial reference, the Kokkos backends) offers to experiments and apps.
#pragma once

#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/engine_state.hpp"
#include "physics/damping.hpp"
#include "physics/material.hpp"
#include "physics/wall_interaction.hpp"
#include "state/energy.hpp"
#include "state/particles.hpp"

namespace dustagg {

// The effects a run simulates; a disabled effect is not computed at all.
struct Effects {
  DampingModel damping = DampingModel::viscoelastic;
  bool rolling = true;
  bool sliding = true;
  bool twisting = true;
};

// The damping models by the names scenes, sweeps and the command line give them.
const std::set<std::string>& damping_model_names();
std::string name_of(DampingModel model);
DampingModel damping_model_named(const std::string& name);  // std::invalid_argument naming the choices

// Numerical knobs that trade accuracy for time (bench/accuracy, docs/accuracy.md); the defaults are
// exact to round-off.
struct Numerics {
  int jkr_newton_iterations = 0;  // 0: solve the contact radius to round-off; n > 0: exactly n Newton steps
  double skin_radii = 0.3;        // Kokkos engine: Verlet skin in monomer radii (any value is exact; docs/accuracy.md)
  bool allow_dt_above_limit = false;  // studies of the limit only (bench/accuracy); never set by scenes
  bool atomic_accumulation = false;   // Kokkos engine: add contact forces with atomics instead of the
                                      // ordered gather (bench/kernels; the sum order then differs)
};

struct EngineConfig {
  Material material;
  Effects effects;
  double dt_s = 0.0;
  int max_contacts_per_particle = 12;  // kissing number of equal spheres
  std::vector<Wall> walls;             // adhesive JKR walls (physics.md §7.2); none: the cost is nil
  Numerics numerics;
  // Ensemble members advanced in one launch: the group of each particle (input order). Particles of
  // different groups never interact; walls act on every group. Empty: one group.
  std::vector<int> particle_group = {};
};

// The group of particle p (0 when the config has none).
inline int group_of(const EngineConfig& config, std::size_t p) {
  return config.particle_group.empty() ? 0 : config.particle_group[p];
}

// How many groups the config's particles form (1 without groups): each has its own energy ledger.
int group_count(const EngineConfig& config);

// Engine::restore's refusal (std::invalid_argument) of a state with fewer ledgers than the config has
// groups. A restored engine takes every ledger of the state: removals may have left groups without
// particles, whose ledgers stay.
void check_ledgers(const EngineState& state, const EngineConfig& config);


// The two contact laws of an engine, with its numerical settings applied.
ContactLaw engine_sphere_law(const EngineConfig& config);
ContactLaw engine_wall_law(const EngineConfig& config);

// Throws std::invalid_argument naming the first impossible setting (dt above 0.05 P_s, a wall normal
// that is not a unit vector, groups that do not match the particles, ...).
void validate(const EngineConfig& config, std::size_t n_particles);

// Raised when a position or velocity stops being finite: names the particle and the step.
struct NonFiniteState : std::runtime_error {
  NonFiniteState(std::size_t particle, std::int64_t step);
  std::size_t particle;
  std::int64_t step;
};

// Raised when an engine cannot allocate its storage (a GPU's memory above all): the bytes it asked for.
struct EngineMemoryError : std::runtime_error {
  EngineMemoryError(const std::string& message, std::size_t bytes_asked);
  std::size_t bytes_asked;
};

// An engine's refusal of a size it could not allocate: what it holds, the bytes, the allocator's reason.
std::string storage_failure_message(const std::string& engine, std::size_t particles, std::size_t bytes, const std::string& reason);

struct ContactSnapshot {
  int i, j;                 // i < j
  double compression_m;     // delta at the last force evaluation
};

class Engine {
 public:
  virtual ~Engine() = default;
  virtual std::string name() const = 0;
  // Advances one velocity-Verlet step (physics.md §5.1).
  virtual void step() = 0;
  virtual const Particles& particles() const = 0;
  // The energy channels of each particle group (group_count of the config; members of an ensemble
  // never interact, so each group's balance holds on its own), and of the whole engine.
  virtual std::vector<EnergyLedger> group_energies() const = 0;
  EnergyLedger energies() const { return sum_of(group_energies()); }
  virtual std::vector<ContactSnapshot> contacts() const = 0;
  // The number of contacts, without building the snapshot (cheap, for every-step statistics).
  virtual std::size_t contact_count() const = 0;
  // The largest compression delta among the monomer-monomer contacts at the last force evaluation
  // (negative when every contact is stretched, 0 without contacts), without building the snapshot:
  // how hard a scene presses its contacts, in a model that stays elastic however hard that is.
  virtual double max_compression_m() const = 0;
  // The largest compression of any monomer-monomer contact at the force evaluations this engine made
  // since it was built or last restored (0 when none was compressed): a run's peak, kept by the engine
  // so that a run need not ask for max_compression_m() after every step (a wait on a device).
  virtual double peak_compression_m() const = 0;
  virtual double time_s() const = 0;
  virtual std::int64_t step_count() const = 0;
  // Bytes of state the engine keeps per particle and per contact (depends on the effects simulated).
  virtual std::size_t bytes_per_particle() const = 0;
  virtual std::size_t bytes_per_contact() const = 0;
  // The complete state, and its restoration: a restored engine continues bit for bit as if it had
  // not stopped (same backend, same configuration).
  virtual EngineState state() const = 0;
  virtual void restore(const EngineState& state) = 0;
  // What an erosion check reads; engines whose state lives elsewhere (a GPU) copy only that. This
  // default takes it from state().
  virtual Observation observe() const;
  // Takes the particles with keep[p] == 0 (p in the original order, as state() and observe() list them)
  // out of the simulation for good, where the engine keeps its data: the others are renumbered in order
  // and go on bit for bit as an engine restored from select_particles(state(), keep) would (energies to
  // round-off: the sums may run in another order), with the dissipation booked so far. A contact between
  // a kept and a removed particle is refused (std::invalid_argument): remove whole fragments. Erosion
  // launches freeze fragments and end members this way.
  virtual void remove_particles(const std::vector<char>& keep) = 0;
};

}  // namespace dustagg
