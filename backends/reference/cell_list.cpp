#include "reference/cell_list.hpp"

#include <algorithm>
#include <array>
#include <cstdint>

#include "physics/cell_index.hpp"

namespace dustagg::reference {
namespace {
using Cell = std::array<std::int64_t, 4>;  // group, then the cell's coordinates
struct Entry {
  Cell cell;
  int particle;
};
}  // namespace

std::vector<std::pair<int, int>> pairs_within(const std::vector<Vec3>& positions, double distance_m,
                                              const std::vector<int>& group) {
  // Cells as wide as the search distance: every partner lies in the 27 cells around a particle.
  const double cell_width_m = distance_m;
  std::vector<Entry> entries;
  entries.reserve(positions.size());
  for (std::size_t p = 0; p < positions.size(); ++p) {
    Cell cell;
    cell[0] = group.empty() ? 0 : group[p];
    for (int k = 0; k < 3; ++k) cell[k + 1] = cell_index(positions[p][k], cell_width_m);
    entries.push_back({cell, static_cast<int>(p)});
  }
  const auto by_cell = [](const Entry& a, const Entry& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.particle < b.particle;
  };
  std::sort(entries.begin(), entries.end(), by_cell);

  const double width2 = cell_width_m * cell_width_m;
  std::vector<std::pair<int, int>> pairs;
  for (const Entry& entry : entries) {
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const Entry key{{entry.cell[0], entry.cell[1] + dx, entry.cell[2] + dy, entry.cell[3] + dz}, -1};
          auto it = std::lower_bound(entries.begin(), entries.end(), key, by_cell);
          for (; it != entries.end() && it->cell == key.cell; ++it) {
            const int i = entry.particle, j = it->particle;
            if (j <= i) continue;
            if ((positions[i] - positions[j]).squaredNorm() < width2) pairs.emplace_back(i, j);
          }
        }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace dustagg::reference
