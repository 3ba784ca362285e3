// A plain uniform-grid cell list: particles sorted by integer cell coordinates, looked up by binary
// search. Cells are unbounded (64-bit coordinates), so a particle far outside the initial domain
// costs nothing special.
#pragma once

#include <utility>
#include <vector>

#include "physics/portability.hpp"

namespace dustagg::reference {

// Every pair (i < j) of the same group whose centres are closer than `distance_m`, in increasing
// (i, j) order. `group` holds each particle's group; empty: all in one.
std::vector<std::pair<int, int>> pairs_within(const std::vector<Vec3>& positions, double distance_m,
                                              const std::vector<int>& group = {});

}  // namespace dustagg::reference
