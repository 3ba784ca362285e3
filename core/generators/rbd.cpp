// Random ballistic deposition (physics.md §6.1): monomers fall along -y at uniform (x, z) and stop at
// the first monomer they meet, or on the bottom wall, each in equilibrium contact with what it lands on.
// (The wall is not in `contacts`: the floor height is an equilibrium by construction.)
#include <cmath>

#include "generators/generator_detail.hpp"

namespace dustagg::detail {

Sample random_ballistic_deposition(const GeneratorOptions& o, const Geometry& g, Random& rng) {
  Sample sample;
  sample.floor_y_m = 0.0;
  // Columns of the base, one d_eq wide: a falling monomer can only land on monomers whose centre is
  // within d_eq of its fall line, so the 3x3 columns around it hold every candidate.
  const double column = g.d_eq_m;
  const int nx = static_cast<int>(std::ceil(o.base_x_m / column)), nz = static_cast<int>(std::ceil(o.base_z_m / column));
  std::vector<std::vector<int>> columns(static_cast<std::size_t>(nx) * nz);
  SpatialHash contacts(4.0 * g.radius_m);
  const bool by_height = o.target_height_m > 0.0;
  while (by_height ? true : static_cast<std::int64_t>(sample.position_m.size()) < o.n) {
    const double x = rng.uniform(g.radius_m, o.base_x_m - g.radius_m);
    const double z = rng.uniform(g.radius_m, o.base_z_m - g.radius_m);
    const int cx = std::min(nx - 1, static_cast<int>(x / column)), cz = std::min(nz - 1, static_cast<int>(z / column));
    double y = g.floor_height_m;  // resting on the wall unless it meets a monomer first
    for (int ix = std::max(0, cx - 1); ix <= std::min(nx - 1, cx + 1); ++ix)
      for (int iz = std::max(0, cz - 1); iz <= std::min(nz - 1, cz + 1); ++iz)
        for (int j : columns[static_cast<std::size_t>(ix) * nz + iz]) {
          const Vec3& p = sample.position_m[j];
          const double h2 = (p.x() - x) * (p.x() - x) + (p.z() - z) * (p.z() - z);
          if (h2 < g.d_eq_m * g.d_eq_m) y = std::max(y, p.y() + std::sqrt(g.d_eq_m * g.d_eq_m - h2));
        }
    if (by_height && y + g.radius_m > o.target_height_m) break;
    // A landing place that also grazes a third monomer (closer than 2r but not at d_eq) would not be
    // force-free: draw a new fall line instead (rare: about 1 % of the drops).
    const Vec3 landing(x, y, z);
    if (!equilibrium_position(contacts, g, landing)) continue;
    contacts.insert(static_cast<int>(sample.position_m.size()), landing);
    columns[static_cast<std::size_t>(cx) * nz + cz].push_back(static_cast<int>(sample.position_m.size()));
    sample.position_m.emplace_back(x, y, z);
  }
  return sample;
}

}  // namespace dustagg::detail
