// Structure of a sample: contacts, fragments, coordination, sizes, filling factor, fractal dimension.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "generators/sample.hpp"
#include "physics/material.hpp"

namespace dustagg {

struct ContactGraph {
  std::vector<std::pair<int, int>> pairs;  // monomers closer than 2r, i < j, sorted
  std::vector<int> on_floor;               // monomers touching the bottom wall (centre below r above it)
};

ContactGraph find_contacts(const Sample& sample, const Material& mat);

// Fragments: connected components of the contact graph. For a cake the bottom wall is a node of the
// graph, so everything held by it is one fragment (physics.md §7.5).
struct Fragments {
  std::vector<int> label;      // per monomer, 0 .. count-1, largest first (ties: lowest monomer index)
  std::vector<int> size;       // monomers per fragment, by label
  int wall_label = -1;         // the fragment holding the wall, if the sample has one
};

Fragments find_fragments(std::size_t n_monomers, const ContactGraph& graph, bool with_wall);

struct ProfileBin {
  double from_m, to_m;   // radius (aggregates, about the centre of mass) or height above the floor (cakes)
  double filling_factor;
};

struct StructureAnalysis {
  std::size_t n_monomers = 0;
  std::size_t n_contacts = 0;       // monomer-monomer
  std::size_t n_wall_contacts = 0;
  double coordination_number = 0;   // mean contacts per monomer, wall contacts included
  double radius_of_gyration_m = 0;
  double outer_radius_m = 0;        // largest centre distance from the centre of mass
  double filling_factor = 0;        // aggregates: inside sqrt(5/3) r_g; cakes: the core box
  std::optional<double> height_m;   // cakes: top of the highest monomer above the floor
  std::optional<double> fractal_dimension;  // aggregates: correlation dimension, N(R) ~ R^D below R_g / 2
  std::size_t largest_component = 0;
  std::size_t n_components = 0;
  std::vector<ProfileBin> profile;
};

StructureAnalysis analyze_structure(const Sample& sample, const Material& mat);

}  // namespace dustagg
