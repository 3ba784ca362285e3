// Sample generators of physics.md §6 with the decisions of §10. Every random draw comes from the seed.
// Every monomer sits at the equilibrium distance d_eq from the monomer(s) it attaches to; a monomer
// that ends up touching another at any other distance (an accidental contact, which would not be
// force-free) is removed, and only the largest connected component is kept.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "generators/sample.hpp"
#include "physics/material.hpp"

namespace dustagg {

// How BAM picks among valid migration positions (physics.md §6.3, §10.8).
enum class MigrationChoice { random, closest, interior };

struct GeneratorOptions {
  std::string kind;                 // one of generator_kinds()
  std::int64_t n = 0;               // number of monomers to place (bcca: a power of two)
  double base_x_m = 100e-6, base_z_m = 100e-6;  // rbd: base of the cake
  double target_height_m = 0.0;     // rbd: deposit until this height instead of n monomers
  double slice_top_fraction = 0.0;    // rbd: remove this fraction of the height from the top
  double cut_sphere_radius_m = 0.0;   // aggregates: keep only monomers within this radius of the centre of mass
  Vec3 cut_box_m = Vec3::Zero();      // aggregates: keep only monomers in this box (edges) about the centre of mass
  std::uint64_t seed = 1;
  MigrationChoice migration = MigrationChoice::random;
};

const std::vector<std::string>& generator_kinds();

// An impossible generator option. `key` names it as scenes and sweeps spell it (n, base_um, height_um,
// slice_top, cut_sphere_um, cut_box_um, migration); the command line writes it --n, --base-um, ...; the
// message says what is wrong without naming it.
struct GeneratorOptionError : std::invalid_argument {
  GeneratorOptionError(std::string key_, const std::string& what) : std::invalid_argument(what), key(std::move(key_)) {}
  std::string key;
};

// Throws GeneratorOptionError for the first impossible option.
void validate(const GeneratorOptions& options, const Material& mat);

// The options a user set (by key) that only some generators use: naming one for a generator that
// ignores it, giving both n and height_um, or giving a length or fraction of 0 (which would mean "not
// set") throws GeneratorOptionError.
void check_options_given(const GeneratorOptions& options, const std::vector<std::string>& given_keys);

Sample generate(const GeneratorOptions& options, const Material& mat);

// Post-processing shared by the generators (physics.md §6). The generators never place a monomer that
// touches another off d_eq; check_force_free verifies it (every contact within 1e-3 delta0 of d_eq, floor
// monomers at their wall equilibrium) and throws std::logic_error otherwise. keep_largest_component keeps
// the largest connected component (for cakes: what the wall holds).
void check_force_free(const Sample& sample, const Material& mat);
void keep_largest_component(Sample& sample, const Material& mat);
// Keep the monomers within radius_m of the centre of mass (or inside a box of the given edges centred
// there), then the largest component.
void cut_sphere(Sample& sample, const Material& mat, double radius_m);
void cut_box(Sample& sample, const Material& mat, const Vec3& edges_m);

}  // namespace dustagg
