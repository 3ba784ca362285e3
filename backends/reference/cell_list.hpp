// A plain uniform-grid cell list: particles sorted by integer cell coordinates, looked up by binary
// search. Cells are unbounded (64-bit coordinates), so a particle far outside the initial domain
// costs nothing special.
#pragma once

#include <utility>
#include <vector>

#include "physics/portability.hpp"

namespace dustagg::reference {

// Every pair (i < j) whose centres are closer than `distance_m`, in increasing (i, j) order.
std::vector<std::pair<int, int>> pairs_within(const std::vector<Vec3>& positions, double distance_m);

}  // namespace dustagg::reference
