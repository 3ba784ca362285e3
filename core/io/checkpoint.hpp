// Checkpoints: an engine's complete state plus what `dustagg run --resume` needs to rebuild the run
// (the scene's text and overrides, the backend, the frames already written), in one HDF5 file that is
// written to a temporary name and renamed, so a kill never leaves a half-written checkpoint.
#pragma once

#include <string>
#include <vector>

#include "engine/engine_state.hpp"
#include "state/energy.hpp"

namespace dustagg {

struct CheckpointInfo {
  std::string scene_path;             // as given on the command line
  std::string scene_text;             // the scene file's text when the run started
  std::vector<std::string> overrides; // --set assignments, in order
  std::string backend;
  std::uint64_t frames_written = 0;   // trajectory frames up to and including this state
  // Carried through resumes, so that the run's summary covers the whole run, not its last invocation.
  std::vector<EnergyLedger> initial_energies;  // per particle group (ensemble member), at step 0
  std::size_t max_contacts = 0;       // the most contacts at any step so far
  double max_compression_m = 0.0;     // the largest compression of any contact at any step so far
};

void write_checkpoint(const std::string& path, const EngineState& state, const CheckpointInfo& info);

// Throws std::runtime_error naming the file and the problem for a missing, corrupt or foreign file.
EngineState read_checkpoint(const std::string& path, CheckpointInfo& info);

}  // namespace dustagg
