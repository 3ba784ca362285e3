// A generated or loaded sample: monomer centres, and for cakes the plane of the bottom wall they rest on.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "physics/portability.hpp"

namespace dustagg {

struct Sample {
  std::string kind;            // generator name ("rbd", "pca", ...) or "loaded"
  std::uint64_t seed = 0;
  std::vector<Vec3> position_m;
  std::optional<double> floor_y_m;  // bottom wall y = floor_y_m with normal +y (cakes only)
  std::vector<std::pair<std::string, double>> parameters;  // generator inputs, recorded in the file
};

}  // namespace dustagg
