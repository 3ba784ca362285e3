// Samples on disk: an H5MD file with one frame of positions (zero velocities), the generator, its
// parameters and seed under /parameters, and for cakes the bottom wall's height. read_sample reads
// those files and any frame of a dustagg trajectory.
#pragma once

#include <optional>
#include <string>

#include "generators/sample.hpp"
#include "physics/material.hpp"

namespace dustagg {

// Writes a new file (fails if it exists: write to a StagedFile's staging path).
void write_sample(const std::string& path, const Sample& sample, const Material& mat);

// The given frame (default: the last) of an H5MD file. Throws std::runtime_error naming the file and
// the problem for a missing, corrupt or foreign file.
Sample read_sample(const std::string& path, std::optional<long> frame = std::nullopt);

// The last frame of a sample file as the start of a run with this material: also refused (naming the
// file) when it was made for monomers of another radius, or when two monomers overlap by more than a
// radius (no contact of the model gets near that; a corrupted or hand-made file does).
Sample read_sample_for_run(const std::string& path, const Material& mat);

}  // namespace dustagg
