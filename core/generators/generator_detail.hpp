// Internals shared by the generator implementations.
#pragma once

#include "generators/generators.hpp"
#include "generators/random.hpp"
#include "generators/spatial_hash.hpp"

namespace dustagg::detail {

struct Geometry {
  double radius_m;
  double d_eq_m;           // 2r - delta0: where every new monomer is placed
  double tolerance_m;      // 1e-3 delta0: how far a contact may be from d_eq and still be force-free
  double floor_height_m;   // r - delta0,w: a monomer in equilibrium contact with the bottom wall
};
Geometry geometry_of(const Material& mat);

// True if a monomer at p would touch no existing monomer except at d_eq (within tolerance).
bool equilibrium_position(const SpatialHash& hash, const Geometry& g, const Vec3& p);

Sample random_ballistic_deposition(const GeneratorOptions& o, const Geometry& g, Random& rng);
Sample particle_cluster_aggregation(const GeneratorOptions& o, const Geometry& g, Random& rng);
Sample cluster_cluster_aggregation(const GeneratorOptions& o, const Geometry& g, Random& rng);

}  // namespace dustagg::detail
