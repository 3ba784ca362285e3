// The box of adhesive walls that holds a cake (physics.md §7.1, §7.2, §10.11): a bottom wall on which
// the floor monomers rest in equilibrium contact, four side walls just out of contact with the
// outermost monomers, and optionally a top wall far above.
#pragma once

#include <optional>
#include <vector>

#include "physics/wall_interaction.hpp"

namespace dustagg {

struct CakeWallOptions {
  bool sides = true;
  double side_height_factor = 1.0;   // side walls reach this many cake heights above the floor
  std::optional<double> top_wall_y_m;  // a top wall (normal -y) at this height
};

// Walls 0 .. holding_walls-1 hold the cake (bottom, then the sides); the top wall, if any, comes last.
struct CakeWalls {
  std::vector<Wall> walls;
  int holding_walls = 0;
  double cake_top_y_m = 0.0;  // highest monomer centre + r
};

// positions: the cake's monomer centres; floor_y_m: the bottom wall's plane (from the sample).
CakeWalls cake_walls(const std::vector<Vec3>& positions_m, double floor_y_m, double radius_m, const CakeWallOptions& options);

}  // namespace dustagg
