// The cell of a uniform grid that holds a coordinate: the one copy of floor(x / w) that the cell lists
// of both engines and the generators' spatial hash use.
#pragma once

#include <cstdint>

#include "portability.hpp"

namespace dustagg {
DUSTAGG_FORMULAS_BEGIN

// Cells beyond +-2^52 (and not-finite coordinates, which land at -2^52) are clamped there: converting a
// quotient outside the range of std::int64_t is undefined behaviour, and 2^52 leaves room to add the
// neighbour offsets and the group strides without overflow. Only a runaway particle gets there; the
// engines' finiteness check reports it at the end of the step.
DUSTAGG_HD std::int64_t cell_index(double coordinate_m, double width_m) {
  constexpr double farthest_cell = 4503599627370496.0;  // 2^52
  return static_cast<std::int64_t>(math::floor(math::fmin(math::fmax(coordinate_m / width_m, -farthest_cell), farthest_cell)));
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
