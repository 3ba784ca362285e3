// A hashed uniform grid of monomer centres for the generators: neighbour queries and the first
// sphere a straight path meets. Unbounded: cells are hashed, so aggregates may grow anywhere.
#pragma once

#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "physics/portability.hpp"

namespace dustagg {

class SpatialHash {
 public:
  explicit SpatialHash(double cell_width_m) : width_(cell_width_m) {}

  void insert(int index, const Vec3& position);
  // Indices of the points closer than `radius_m` to p, in no particular order.
  void neighbours(const Vec3& p, double radius_m, std::vector<int>& out) const;

  struct Hit {
    int index;
    double t;  // path length to the contact point
  };
  // The first point whose sphere of radius hit_radius_m (at most half the cell width) the path
  // start + t d (t >= 0, d a unit vector) enters, if any, before t_max.
  std::optional<Hit> first_hit(const Vec3& start, const Vec3& d, double hit_radius_m, double t_max) const;

  const std::vector<Vec3>& points() const { return points_; }

 private:
  using Key = std::uint64_t;
  Key key(std::int64_t ix, std::int64_t iy, std::int64_t iz) const;
  std::int64_t cell(double x) const;

  double width_;
  std::vector<Vec3> points_;  // by index, as inserted
  std::unordered_map<Key, std::vector<int>> cells_;
};

}  // namespace dustagg
