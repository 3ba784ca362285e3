#include "analysis/structure.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "generators/spatial_hash.hpp"

namespace dustagg {

ContactGraph find_contacts(const Sample& sample, const Material& mat) {
  const double contact_distance = 2.0 * mat.radius_m;
  SpatialHash hash(2.0 * contact_distance);  // a query of radius 2r then looks at no more than 8 cells
  ContactGraph graph;
  std::vector<int> near;
  for (std::size_t i = 0; i < sample.position_m.size(); ++i) {
    hash.neighbours(sample.position_m[i], contact_distance, near);
    for (int j : near) graph.pairs.emplace_back(j, static_cast<int>(i));  // j < i: inserted earlier
    hash.insert(static_cast<int>(i), sample.position_m[i]);
    if (sample.floor_y_m && sample.position_m[i].y() - *sample.floor_y_m < mat.radius_m)
      graph.on_floor.push_back(static_cast<int>(i));
  }
  std::sort(graph.pairs.begin(), graph.pairs.end());
  return graph;
}

Fragments find_fragments(std::size_t n, const ContactGraph& graph, bool with_wall) {
  // Union-find; the wall, if any, is node n.
  std::vector<int> parent(n + 1);
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const auto unite = [&](int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  for (const auto& [i, j] : graph.pairs) unite(i, j);
  if (with_wall)
    for (int i : graph.on_floor) unite(i, static_cast<int>(n));

  std::vector<int> root_size(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++root_size[find(static_cast<int>(i))];
  std::vector<int> roots;
  for (std::size_t i = 0; i <= n; ++i)
    if (static_cast<int>(i) == find(static_cast<int>(i)) && (root_size[i] > 0 || (with_wall && i == n)))
      roots.push_back(static_cast<int>(i));
  std::stable_sort(roots.begin(), roots.end(), [&](int a, int b) { return root_size[a] > root_size[b]; });
  std::vector<int> label_of_root(n + 1, -1);
  Fragments out;
  for (int root : roots) {
    label_of_root[root] = static_cast<int>(out.size.size());
    out.size.push_back(root_size[root]);
  }
  out.label.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.label[i] = label_of_root[find(static_cast<int>(i))];
  if (with_wall) out.wall_label = label_of_root[find(static_cast<int>(n))];
  return out;
}

namespace {

// Fractal dimension from the mean number of monomers within R of a monomer, N(R) ~ R^D: the least-
// squares slope of log N against log R for R from 2 d_eq to R_g / 2, averaged over up to 400 centres
// spread evenly through the sample (the centre of mass of a fractal may lie in a void, so N(<R) about
// it is no measure).
std::optional<double> correlation_dimension(const std::vector<Vec3>& x, double r_min, double r_max) {
  if (!(r_max > 2.0 * r_min) || x.size() < 16) return std::nullopt;
  constexpr int n_radii = 12;
  std::vector<double> radii(n_radii), counts(n_radii, 0.0);
  for (int k = 0; k < n_radii; ++k) radii[k] = r_min * std::pow(r_max / r_min, k / (n_radii - 1.0));
  const std::size_t stride = std::max<std::size_t>(1, x.size() / 400);
  std::size_t centres = 0;
  for (std::size_t c = 0; c < x.size(); c += stride, ++centres)
    for (const Vec3& p : x) {
      const double d = (p - x[c]).norm();
      for (int k = 0; k < n_radii; ++k) counts[k] += d < radii[k];
    }
  double mx = 0, my = 0;
  for (int k = 0; k < n_radii; ++k) mx += std::log(radii[k]), my += std::log(counts[k] / centres);
  mx /= n_radii, my /= n_radii;
  double sxy = 0, sxx = 0;
  for (int k = 0; k < n_radii; ++k) {
    const double dx = std::log(radii[k]) - mx;
    sxy += dx * (std::log(counts[k] / centres) - my), sxx += dx * dx;
  }
  return sxy / sxx;
}

}  // namespace

StructureAnalysis analyze_structure(const Sample& sample, const Material& mat) {
  const std::vector<Vec3>& x = sample.position_m;
  const double r = mat.radius_m;
  const double monomer_volume = 4.0 / 3.0 * math::pi() * r * r * r;
  const ContactGraph graph = find_contacts(sample, mat);
  const Fragments fragments = find_fragments(x.size(), graph, sample.floor_y_m.has_value());

  StructureAnalysis a;
  a.n_monomers = x.size();
  a.n_contacts = graph.pairs.size();
  a.n_wall_contacts = graph.on_floor.size();
  a.n_components = fragments.size.size();
  a.largest_component = fragments.size.empty() ? 0 : static_cast<std::size_t>(fragments.size.front());
  if (x.empty()) return a;
  a.coordination_number = (2.0 * a.n_contacts + a.n_wall_contacts) / static_cast<double>(x.size());

  const Vec3 com = centre_of_mass(x);
  std::vector<double> distance(x.size());
  double sum_r2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    distance[i] = (x[i] - com).norm();
    sum_r2 += distance[i] * distance[i];
  }
  std::sort(distance.begin(), distance.end());
  a.radius_of_gyration_m = std::sqrt(sum_r2 / x.size());
  a.outer_radius_m = distance.back();

  if (sample.floor_y_m) {
    // Cake: core box 3r in from the sides of the monomers' extent, 10 % of the height off the bottom
    // and 20 % off the top; filling factor from the centres inside it.
    const double floor = *sample.floor_y_m;
    Vec3 lo = x.front(), hi = x.front();
    for (const Vec3& p : x) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    a.height_m = hi.y() + r - floor;
    const double x0 = lo.x() - r + 3 * r, x1 = hi.x() + r - 3 * r, z0 = lo.z() - r + 3 * r, z1 = hi.z() + r - 3 * r;
    const double y0 = floor + 0.1 * *a.height_m, y1 = floor + 0.8 * *a.height_m;
    std::size_t inside = 0;
    for (const Vec3& p : x)
      inside += p.x() >= x0 && p.x() < x1 && p.z() >= z0 && p.z() < z1 && p.y() >= y0 && p.y() < y1;
    const double box = std::max(0.0, x1 - x0) * std::max(0.0, z1 - z0) * (y1 - y0);
    a.filling_factor = box > 0 ? inside * monomer_volume / box : 0.0;
    // Height profile in slabs of one diameter over the core footprint.
    const double slab = 2 * r;
    const int bins = static_cast<int>(std::ceil(*a.height_m / slab));
    std::vector<std::size_t> counts(bins, 0);
    for (const Vec3& p : x)
      if (p.x() >= x0 && p.x() < x1 && p.z() >= z0 && p.z() < z1)
        ++counts[std::min(bins - 1, std::max(0, static_cast<int>((p.y() - floor) / slab)))];
    for (int b = 0; b < bins; ++b)
      a.profile.push_back({b * slab, (b + 1) * slab,
                           box > 0 ? counts[b] * monomer_volume / ((x1 - x0) * (z1 - z0) * slab) : 0.0});
  } else {
    // Aggregate: sphere of radius sqrt(5/3) r_g (the radius of a homogeneous sphere with that r_g).
    const double radius = std::sqrt(5.0 / 3.0) * a.radius_of_gyration_m;
    const auto inside = std::lower_bound(distance.begin(), distance.end(), radius) - distance.begin();
    a.filling_factor = radius > 0 ? inside * std::pow(r / radius, 3) : 0.0;
    a.fractal_dimension = correlation_dimension(x, 2.0 * (2 * r), 0.5 * a.radius_of_gyration_m);
    const double shell = 2 * r;
    for (double from = 0; from < a.outer_radius_m; from += shell) {
      const auto lo_it = std::lower_bound(distance.begin(), distance.end(), from);
      const auto hi_it = std::lower_bound(distance.begin(), distance.end(), from + shell);
      const double volume = 4.0 / 3.0 * math::pi() * (std::pow(from + shell, 3) - std::pow(from, 3));
      a.profile.push_back({from, from + shell, (hi_it - lo_it) * monomer_volume / volume});
    }
  }
  return a;
}

}  // namespace dustagg
