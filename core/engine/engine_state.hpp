// Everything an engine needs to continue a run exactly where it stopped: written to checkpoints and
// read back by --resume. Between steps no contact is "new", so that flag is not part of the state.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "physics/contact_interaction.hpp"
#include "physics/wall_interaction.hpp"
#include "state/energy.hpp"
#include "state/particles.hpp"

namespace dustagg {

struct ContactRecord {
  int i, j;                         // i < j
  TangentialHistory tangential;     // body-frame pointers and twist
  Vec3 normal_old;                  // normal of the last evaluation
  double compression_m;             // delta of the last evaluation
  double damping_force_old_N;       // damping force of the last evaluation
  SpringEnergies springs_old;       // spring energies of the last evaluation
};

struct EngineState {
  std::int64_t step = 0;
  Particles particles;
  std::vector<Vec3> force_N, torque_Nm;  // at the current positions (the next step's "old" ones)
  std::vector<ContactRecord> contacts;   // in the engine's storage order
  std::vector<WallContact> wall_contacts;  // particle-major: [particle * walls + wall], original order
  // Per particle group (EngineConfig::particle_group; one without groups): the elastic channels of the
  // last evaluation and the dissipated ones accumulated so far (kinetic ones zero: the particles hold them).
  std::vector<EnergyLedger> ledgers;
  // The original indices in the engine's storage order (its locality sort), so that a restored engine
  // stores, and so sums its energies, exactly as the one saved did; empty: the original order. Engines
  // that never reorder (the reference) leave it empty and ignore it.
  std::vector<std::int64_t> storage_order;
};

// What an erosion check reads of an engine (Engine::observe), far less than its state: the particles,
// the monomer-monomer contacts as pairs, and which walls each particle touches; no spring, pointer,
// force or wall-contact history.
struct Observation {
  std::int64_t step = 0;
  Particles particles;                        // original order
  std::vector<std::pair<int, int>> contacts;  // original indices, in the order state() lists them
  std::vector<int> wall_bits;                 // per particle: bit w set while it touches wall w
};

// The observation of a state (walls: the number of walls its wall contacts are for).
Observation observation_of(const EngineState& state, std::size_t walls);

// The part of a state that `keep` selects, renumbered in order (contacts between kept particles only).
EngineState select_particles(const EngineState& state, const std::vector<char>& keep, std::size_t walls);

// The index each particle that `keep` keeps has among the kept ones (their order kept), -1 for the
// others; throws std::invalid_argument unless keep has one entry per particle.
std::vector<int> kept_numbering(const std::vector<char>& keep, std::size_t n_particles);

// The entries of `values` (one per particle, or none) that `keep` keeps, in order: an ensemble's groups
// after a removal.
std::vector<int> kept_entries(const std::vector<int>& values, const std::vector<char>& keep);

// Engine::remove_particles' refusal of a cut: `cut` contacts join a kept particle to a removed one.
std::string cut_contacts_message(std::size_t cut);

}  // namespace dustagg
