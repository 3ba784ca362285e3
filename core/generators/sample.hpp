// A generated or loaded sample: monomer centres, and for cakes the plane of the bottom wall they rest on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "physics/portability.hpp"
#include "state/parameters.hpp"

namespace dustagg {

// The mean of a set of monomer centres (equal masses); the origin for an empty set.
inline Vec3 centre_of_mass(const std::vector<Vec3>& positions_m) {
  Vec3 sum = Vec3::Zero();
  for (const Vec3& x : positions_m) sum += x;
  return positions_m.empty() ? sum : Vec3(sum / static_cast<double>(positions_m.size()));
}

struct Sample {
  std::string kind;            // generator name ("rbd", "pca", ...) or "loaded"
  std::uint64_t seed = 0;
  std::vector<Vec3> position_m;
  std::optional<double> floor_y_m;  // bottom wall y = floor_y_m with normal +y (cakes only)
  std::optional<double> radius_m;   // the monomer radius a loaded file was written for
  std::vector<Vec3> velocity_m_s;   // a loaded frame's velocities (empty for generated samples: at rest)
  double time_s = 0.0;              // a loaded frame's time
  RunParameters parameters;         // generator inputs, recorded in the file
};

}  // namespace dustagg
