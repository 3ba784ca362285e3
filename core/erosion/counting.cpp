#include "erosion/counting.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace dustagg {

namespace {
int find_root(std::vector<int>& parent, int k) {
  while (parent[k] != k) k = parent[k] = parent[parent[k]];
  return k;
}
}  // namespace

Components connected_components(const ErosionGraph& g, bool floor_alone_holds) {
  const int n = static_cast<int>(g.n_monomers), wall = n;  // node n: the walls
  std::vector<int> parent(n + 1);
  std::iota(parent.begin(), parent.end(), 0);
  const auto join = [&](int a, int b) { parent[find_root(parent, a)] = find_root(parent, b); };
  for (const auto& [i, j] : g.contacts) {
    if (i < 0 || j < 0 || i >= n || j >= n) throw std::out_of_range("a contact names a monomer that does not exist");
    join(i, j);
  }
  for (int p : g.floor_held) join(p, wall);
  if (!floor_alone_holds)
    for (int p : g.side_wall_held) join(p, wall);
  Components out;
  std::vector<int> label_of_root(n + 1, -1);
  out.label.resize(n);
  for (int p = 0; p < n; ++p) {
    const int root = find_root(parent, p);
    if (label_of_root[root] < 0) label_of_root[root] = static_cast<int>(out.size.size()), out.size.push_back(0);
    out.label[p] = label_of_root[root];
    ++out.size[out.label[p]];
  }
  out.wall_label = label_of_root[find_root(parent, wall)];  // -1 unless a monomer joined the walls
  return out;
}

ErosionCount count_erosion(const ErosionGraph& g, int size_threshold, std::vector<char>* in_body_out) {
  const Components c = connected_components(g);
  const std::size_t n_projectile = g.n_monomers - g.n_target;
  if (n_projectile == 0) throw std::invalid_argument("erosion efficiency needs at least one projectile monomer");
  std::vector<char> in_body(c.size.size(), 0);
  for (std::size_t k = 0; k < c.size.size(); ++k)
    in_body[k] = g.cake ? static_cast<int>(k) == c.wall_label : c.size[k] >= static_cast<std::size_t>(size_threshold);
  std::vector<char> has_target(c.size.size(), 0);
  for (std::size_t p = 0; p < g.n_target; ++p) has_target[c.label[p]] = 1;
  std::vector<char> unresolved(c.size.size(), 0);
  if (!g.unresolved.empty())
    for (std::size_t p = g.n_target; p < g.n_monomers; ++p) unresolved[c.label[p]] |= g.unresolved[p];
  ErosionCount out;
  for (std::size_t k = 0; k < c.size.size(); ++k) {
    if (in_body[k]) out.n_body += c.size[k];
    else ++out.fragments;
    if (has_target[k]) out.target_fragment_sizes.push_back(c.size[k]);
    else if (!unresolved[k]) out.bounced_fragment_sizes.push_back(c.size[k]);
  }
  for (auto* sizes : {&out.target_fragment_sizes, &out.bounced_fragment_sizes}) std::sort(sizes->rbegin(), sizes->rend());
  out.n_largest = g.cake ? (c.wall_label >= 0 ? c.size[c.wall_label] : 0) : *std::max_element(c.size.begin(), c.size.end());
  for (std::size_t p = 0; p < g.n_monomers; ++p) {
    const bool body = in_body[c.label[p]];
    if (p < g.n_target) out.eroded_target += !body;
    else if (body) ++out.accreted_projectile;
    else if (!g.unresolved.empty() && g.unresolved[p]) ++out.unresolved_projectile;
    else out.bounced_projectile += !has_target[c.label[p]];
  }
  if (g.cake) {
    const Components floor_alone = connected_components(g, /*floor_alone_holds=*/true);
    for (std::size_t p = 0; p < g.n_target; ++p)
      out.side_wall_held_target += in_body[c.label[p]] && floor_alone.label[p] != floor_alone.wall_label;
  }
  if (in_body_out) {
    in_body_out->assign(g.n_monomers, 0);
    for (std::size_t p = 0; p < g.n_monomers; ++p) (*in_body_out)[p] = in_body[c.label[p]];
  }
  const double n_target = static_cast<double>(g.n_target), n_p = static_cast<double>(n_projectile);
  out.epsilon = (n_target - static_cast<double>(out.n_body)) / n_p;
  out.epsilon_max = (n_target - static_cast<double>(out.n_largest)) / n_p;
  return out;
}

}  // namespace dustagg
