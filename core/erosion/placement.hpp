// Targets and projectiles of the erosion experiments (physics.md §7.1-§7.4): where each projectile
// starts and how it moves, the walls of a cake's box, and the fixed run time of the original protocol
// (used here only as the fallback of the physical stopping rule).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "physics/material.hpp"
#include "physics/wall_interaction.hpp"
#include "state/particles.hpp"

namespace dustagg {

enum class ErosionProtocol { cake_normal, cake_random, aggregate };
enum class ImpactRule { sqrt_u, cbrt_u };  // b = sqrt(u) (uniform per cross-section, default) or u^(1/3) (§10.2)

ErosionProtocol protocol_from_name(const std::string& name);  // cake_normal | cake_random | aggregate
const char* protocol_name(ErosionProtocol p);

struct ProjectileOptions {
  ErosionProtocol protocol = ErosionProtocol::cake_normal;
  double speed_m_s = 15.0;
  int count = 100;                 // projectiles per barrage
  int size = 1;                    // monomers per projectile: > 1 is a fresh PCA aggregate (§7.4)
  std::uint64_t seed = 1;
  double edge_margin_m = 5e-6;     // cakes: the footprint shrinks by this on each side
  double injection_m = 5e-6;       // H_inj (normal incidence) or D (random directions, aggregates)
  ImpactRule impact_rule = ImpactRule::sqrt_u;
  double min_vertical = 0.17;      // cake_random: |d_y| above this (no impact within ~9.8 deg of grazing)
};

// The target as the run sees it: monomer centres, and for cakes the floor plane.
struct TargetBody {
  std::vector<Vec3> position_m;
  std::optional<double> floor_y_m;
};

struct Projectiles {
  Particles particles;                 // all monomers of all projectiles
  std::vector<std::size_t> first;      // projectile k holds [first[k], first[k + 1])
  std::vector<Vec3> direction;         // unit direction of flight per projectile
  std::vector<double> impact_parameter;  // b (units of R_out), aggregates only
};

// Draws every projectile of a barrage from the seed (physics.md §7). Each starts out of contact with
// the target and with every other projectile (centres more than 2.02 r apart) and its line of flight
// meets the target. Throws std::runtime_error when no free place can be found.
Projectiles place_projectiles(const TargetBody& target, const Material& mat, const ProjectileOptions& options);

// The box of a cake (physics.md §7.1, §7.2): bottom and side walls hold the cake (holding_walls of
// them, first), then a top wall. Aggregates have no walls.
struct ErosionWalls {
  std::vector<Wall> walls;
  int holding_walls = 0;
};
ErosionWalls erosion_walls(const TargetBody& target, const Material& mat, const ProjectileOptions& options);

// A cake's height: the top of its highest monomer above its floor.
double cake_height_m(const TargetBody& cake, double radius_m);

// The original program's fixed run time (physics.md §7.1-§7.3).
double protocol_duration_s(const TargetBody& target, const ProjectileOptions& options);

// Centre of mass and largest centre distance of a set of monomers.
struct Extent {
  Vec3 centre_m;
  double outer_radius_m;
};
Extent extent_of(const std::vector<Vec3>& positions_m);

}  // namespace dustagg
