// Erosion efficiency (physics.md §7.5) from the particle-particle contact graph: for cakes what is no
// longer bound to the wall-held body, for aggregates what is not in a fragment of at least `threshold`
// monomers; accreted, eroded, bounced and unresolved (never arrived) monomers reported separately.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace dustagg {

struct ErosionGraph {
  std::size_t n_monomers = 0;           // target monomers [0, n_target), then projectile monomers
  std::size_t n_target = 0;
  std::vector<std::pair<int, int>> contacts;  // particle-particle contacts
  // Cakes only: monomers in contact with the floor, and those touching a side wall but not the floor; the
  // holding walls are one node of the graph.
  std::vector<int> floor_held, side_wall_held;
  std::vector<char> unresolved;         // per monomer, if given: of a projectile that neither hit nor missed yet
  bool cake = false;
};

struct ErosionCount {
  double epsilon = 0.0;           // (N_target - N_body) / N_p
  double epsilon_max = 0.0;       // aggregates: (N_target - N_largest) / N_p; cakes: the same as epsilon
  std::size_t n_body = 0;         // cakes: monomers bound to the walls; aggregates: in fragments >= threshold
  std::size_t n_largest = 0;      // the largest fragment (cakes: the wall-held one)
  std::size_t fragments = 0;      // connected components apart from the body
  std::size_t eroded_target = 0;       // target monomers outside the body
  std::size_t accreted_projectile = 0; // projectile monomers in the body
  std::size_t bounced_projectile = 0;  // projectile monomers that hit and left in fragments without target monomers
  std::size_t unresolved_projectile = 0;  // projectile monomers that never reached the target (still on their way)
  // Cakes: target monomers in the body only through a side wall, outside it were the floor alone to hold
  // (pieces of the cake's margin that lean on a side wall; docs/reproduction.md §4).
  std::size_t side_wall_held_target = 0;
  // Monomers per connected component, largest first: those holding target monomers (the body's among
  // them), and those of projectile monomers only that hit and left, whatever their size (a projectile that
  // stays whole counts in the body at or above the threshold; unresolved ones are not listed).
  std::vector<std::size_t> target_fragment_sizes, bounced_fragment_sizes;
};

// Component label per monomer (union-find over the contacts), and for cakes the label of the holding
// walls (-1 when nothing touches them), which are one node of the graph: the floor and, unless
// `floor_alone_holds`, the side walls.
struct Components {
  std::vector<int> label;
  std::vector<std::size_t> size;
  int wall_label = -1;
};
Components connected_components(const ErosionGraph& graph, bool floor_alone_holds = false);

// in_body, if given, receives per monomer whether it belongs to the body.
ErosionCount count_erosion(const ErosionGraph& graph, int size_threshold, std::vector<char>* in_body = nullptr);

}  // namespace dustagg
