#include "generators/spatial_hash.hpp"

#include "physics/cell_index.hpp"

namespace dustagg {

std::int64_t SpatialHash::cell(double x) const { return cell_index(x, width_); }

SpatialHash::Key SpatialHash::key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const {
  // 21 bits per axis, wrapped: distinct cells may share a key only 2^21 cells apart, which the
  // distance checks below then reject.
  const auto wrap = [](std::int64_t v) { return static_cast<Key>(v) & ((Key{1} << 21) - 1); };
  return (wrap(ix) << 42) | (wrap(iy) << 21) | wrap(iz);
}

void SpatialHash::insert(int index, const Vec3& p) {
  if (static_cast<std::size_t>(index) >= points_.size()) points_.resize(index + 1, Vec3::Zero());
  points_[index] = p;
  cells_[key(cell(p.x()), cell(p.y()), cell(p.z()))].push_back(index);
}

void SpatialHash::neighbours(const Vec3& p, double radius_m, std::vector<int>& out) const {
  // Only the cells that overlap the query's bounding box: at most 2 per axis when the radius is at
  // most half a cell (hash look-ups, not distance checks, are the cost here).
  out.clear();
  const std::int64_t x0 = cell(p.x() - radius_m), x1 = cell(p.x() + radius_m);
  const std::int64_t y0 = cell(p.y() - radius_m), y1 = cell(p.y() + radius_m);
  const std::int64_t z0 = cell(p.z() - radius_m), z1 = cell(p.z() + radius_m);
  for (std::int64_t ix = x0; ix <= x1; ++ix)
    for (std::int64_t iy = y0; iy <= y1; ++iy)
      for (std::int64_t iz = z0; iz <= z1; ++iz) {
        const auto it = cells_.find(key(ix, iy, iz));
        if (it == cells_.end()) continue;
        for (int j : it->second)
          if ((points_[j] - p).squaredNorm() < radius_m * radius_m) out.push_back(j);
      }
}

std::optional<SpatialHash::Hit> SpatialHash::first_hit(const Vec3& start, const Vec3& d, double hit_radius_m,
                                                       double t_max) const {
  // March along the path in steps of half a cell; at each stop, test the points of the 27 cells
  // around it. A sphere entered at t lies within a quarter cell plus the hit radius (at most half a
  // cell) of the nearest stop, so in one of those cells. Stop once the best hit lies behind us.
  std::optional<Hit> best;
  const double stride = 0.5 * width_;
  for (double s = 0.0; s <= t_max + stride; s += stride) {
    if (best && best->t < s - stride) break;
    const Vec3 p = start + s * d;
    const std::int64_t cx = cell(p.x()), cy = cell(p.y()), cz = cell(p.z());
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (int j : it->second) {
            // Smallest t >= 0 with |start + t d - x_j| = hit radius: t = a - sqrt(a^2 - |w|^2 + R^2).
            const Vec3 w = points_[j] - start;
            const double a = w.dot(d);
            const double disc = a * a - w.squaredNorm() + hit_radius_m * hit_radius_m;
            if (disc < 0.0) continue;
            const double t = a - std::sqrt(disc);
            if (t < 0.0 || t > t_max) continue;
            if (!best || t < best->t || (t == best->t && j < best->index)) best = Hit{j, t};
          }
        }
  }
  return best;
}

}  // namespace dustagg
