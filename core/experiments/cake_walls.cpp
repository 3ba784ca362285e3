#include "experiments/cake_walls.hpp"

#include <stdexcept>

namespace dustagg {

CakeWalls cake_walls(const std::vector<Vec3>& positions_m, double floor_y_m, double radius_m, const CakeWallOptions& options) {
  if (positions_m.empty()) throw std::invalid_argument("a cake without monomers has no walls");
  Vec3 lo = positions_m.front(), hi = lo;
  for (const Vec3& x : positions_m) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  CakeWalls out;
  out.cake_top_y_m = hi.y() + radius_m;
  out.walls.push_back({Vec3(0.0, floor_y_m, 0.0), Vec3::UnitY(), 1e300});
  if (options.sides) {
    // A side plane at (outermost centre + r) is touched at zero compression: out of contact until
    // something presses on it.
    const double top = floor_y_m + options.side_height_factor * (out.cake_top_y_m - floor_y_m);
    for (int axis : {0, 2}) {
      Vec3 normal = Vec3::Zero();
      normal[axis] = 1.0;
      Vec3 low = Vec3::Zero(), high = Vec3::Zero();
      low[axis] = lo[axis] - radius_m;
      high[axis] = hi[axis] + radius_m;
      out.walls.push_back({low, normal, top});
      out.walls.push_back({high, -normal, top});
    }
  }
  out.holding_walls = static_cast<int>(out.walls.size());
  if (options.top_wall_y_m) out.walls.push_back({Vec3(0.0, *options.top_wall_y_m, 0.0), -Vec3::UnitY(), 1e300});
  return out;
}

}  // namespace dustagg
