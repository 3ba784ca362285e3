#include "erosion/placement.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

#include "experiments/cake_walls.hpp"
#include "generators/generators.hpp"
#include "generators/random.hpp"
#include "generators/spatial_hash.hpp"
#include "physics/contact_law.hpp"

namespace dustagg {

ErosionProtocol protocol_from_name(const std::string& name) {
  if (name == "cake_normal") return ErosionProtocol::cake_normal;
  if (name == "cake_random") return ErosionProtocol::cake_random;
  if (name == "aggregate") return ErosionProtocol::aggregate;
  throw std::invalid_argument(fmt::format("unknown protocol '{}' (cake_normal, cake_random, aggregate)", name));
}

const char* protocol_name(ErosionProtocol p) {
  return p == ErosionProtocol::cake_normal ? "cake_normal" : p == ErosionProtocol::cake_random ? "cake_random" : "aggregate";
}

Extent extent_of(const std::vector<Vec3>& positions_m) {
  Extent e{centre_of_mass(positions_m), 0.0};
  for (const Vec3& x : positions_m) e.outer_radius_m = std::max(e.outer_radius_m, (x - e.centre_m).norm());
  return e;
}

namespace {

bool is_cake(ErosionProtocol p) { return p != ErosionProtocol::aggregate; }

// Lateral bounds of the cake's monomer centres and the top of its highest monomer.
struct CakeBounds {
  Vec3 lo, hi;
  double top_y_m;
};
CakeBounds cake_bounds(const TargetBody& t, double r) {
  CakeBounds b{t.position_m.front(), t.position_m.front(), 0.0};
  for (const Vec3& x : t.position_m) b.lo = b.lo.cwiseMin(x), b.hi = b.hi.cwiseMax(x);
  b.top_y_m = b.hi.y() + r;
  return b;
}

// Keeps every monomer placed so far (target and projectiles) for the overlap test.
class Occupancy {
 public:
  Occupancy(const std::vector<Vec3>& target, double r) : hash_(4.1 * r), clearance_(2.02 * r) {
    for (const Vec3& x : target) hash_.insert(count_++, x);
  }
  bool free(const std::vector<Vec3>& monomers) const {
    std::vector<int> near;
    for (const Vec3& x : monomers) {
      hash_.neighbours(x, clearance_, near);
      if (!near.empty()) return false;
    }
    return true;
  }
  void add(const std::vector<Vec3>& monomers) {
    for (const Vec3& x : monomers) hash_.insert(count_++, x);
  }

 private:
  SpatialHash hash_;
  double clearance_;
  int count_ = 0;
};

// A projectile's monomers about its centre: one monomer, or a fresh PCA aggregate in a random orientation.
std::vector<Vec3> projectile_shape(const Material& mat, int size, std::uint64_t seed, Random& rng) {
  if (size == 1) return {Vec3::Zero()};
  GeneratorOptions g;
  g.kind = "pca";
  g.n = size;
  g.seed = seed;
  const Sample s = generate(g, mat);
  const Extent e = extent_of(s.position_m);
  const Quat turn = rng.rotation();
  std::vector<Vec3> out;
  for (const Vec3& x : s.position_m) out.push_back(turn * (x - e.centre_m));
  return out;
}

}  // namespace

Projectiles place_projectiles(const TargetBody& target, const Material& mat, const ProjectileOptions& o) {
  if (target.position_m.empty()) throw std::invalid_argument("the target has no monomers");
  if (is_cake(o.protocol) && !target.floor_y_m) throw std::invalid_argument("a cake protocol needs a cake (a sample with a floor)");
  const double r = mat.radius_m;
  const double d_eq = 2.0 * r - sphere_sphere_law(mat).delta0_m;
  Random rng(o.seed);
  Occupancy occupied(target.position_m, r);
  SpatialHash target_only(4.1 * r);  // the hit test looks at the target alone, not at earlier projectiles
  for (std::size_t k = 0; k < target.position_m.size(); ++k) target_only.insert(static_cast<int>(k), target.position_m[k]);
  Projectiles out;
  const Extent extent = extent_of(target.position_m);
  const CakeBounds bounds = cake_bounds(target, r);
  const double footprint_lo_x = bounds.lo.x() + o.edge_margin_m, footprint_hi_x = bounds.hi.x() - o.edge_margin_m;
  const double footprint_lo_z = bounds.lo.z() + o.edge_margin_m, footprint_hi_z = bounds.hi.z() - o.edge_margin_m;
  if (is_cake(o.protocol) && (footprint_hi_x <= footprint_lo_x || footprint_hi_z <= footprint_lo_z))
    throw std::invalid_argument(fmt::format("the edge margin {:.3g} um leaves no footprint on this cake", o.edge_margin_m * 1e6));

  for (int k = 0; k < o.count; ++k) {
    const std::vector<Vec3> shape = projectile_shape(mat, o.size, o.seed * 1000003 + static_cast<std::uint64_t>(k), rng);
    const double projectile_radius = extent_of(shape).outer_radius_m;
    bool placed = false;
    for (int attempt = 0; attempt < 10000 && !placed; ++attempt) {
      Vec3 centre, direction;  // direction of flight
      double b = 0.0;
      if (o.protocol == ErosionProtocol::cake_normal) {
        // §7.1: x, z uniform in the footprint, y uniform in [y_top, y_top + H_inj), straight down.
        centre = Vec3(rng.uniform(footprint_lo_x, footprint_hi_x), bounds.top_y_m + rng.uniform(0.0, o.injection_m) + projectile_radius,
                      rng.uniform(footprint_lo_z, footprint_hi_z));
        direction = -Vec3::UnitY();
      } else if (o.protocol == ErosionProtocol::cake_random) {
        // §7.2: isotropic, downwards, not within ~9.8 deg of grazing; aimed at a point of the top plane;
        // started up to D back along the line, but never outside the lateral box.
        do {
          direction = rng.direction();
          direction.y() = -std::fabs(direction.y());
        } while (!(std::fabs(direction.y()) > o.min_vertical));
        const Vec3 aim(rng.uniform(footprint_lo_x, footprint_hi_x), bounds.top_y_m + projectile_radius,
                       rng.uniform(footprint_lo_z, footprint_hi_z));
        double s = rng.uniform(0.0, o.injection_m);
        for (int axis : {0, 2}) {
          const double along = -direction[axis];  // the start moves by s * along on this axis
          if (along > 0.0) s = std::min(s, (bounds.hi[axis] - aim[axis]) / along);
          if (along < 0.0) s = std::min(s, (bounds.lo[axis] - aim[axis]) / along);
        }
        centre = aim - std::max(0.0, s) * direction;
      } else {
        // §7.3, §7.4: isotropic direction, impact parameter b R_out, distance uniform in shell volume.
        const Vec3 d = rng.direction();  // the projectile comes from +d and flies along -d
        const Vec3 n = rng.perpendicular(d);
        const double u = rng.uniform();
        b = o.impact_rule == ImpactRule::sqrt_u ? std::sqrt(u) : std::cbrt(u);
        const Vec3 offset = extent.centre_m + b * extent.outer_radius_m * n;
        // The line of flight must meet some target monomer's sphere of radius d_eq.
        const double reach = extent.outer_radius_m + 4.0 * r;
        if (!target_only.first_hit(offset + reach * d, -d, d_eq, 2.0 * reach)) continue;
        const double inner = extent.outer_radius_m + projectile_radius + 2.02 * r, outer = inner + o.injection_m;
        const double s = std::cbrt(rng.uniform() * (outer * outer * outer - inner * inner * inner) + inner * inner * inner);
        centre = offset + s * d;
        direction = -d;
      }
      std::vector<Vec3> monomers;
      for (const Vec3& x : shape) monomers.push_back(centre + x);
      if (!occupied.free(monomers)) continue;
      occupied.add(monomers);
      out.first.push_back(out.particles.size());
      for (const Vec3& x : monomers) out.particles.add(x, o.speed_m_s * direction);
      out.direction.push_back(direction);
      out.impact_parameter.push_back(b);
      placed = true;
    }
    if (!placed) throw std::runtime_error(fmt::format("no free place for projectile {} of {} in 10000 attempts", k, o.count));
  }
  out.first.push_back(out.particles.size());
  return out;
}

ErosionWalls erosion_walls(const TargetBody& target, const Material& mat, const ProjectileOptions& o) {
  ErosionWalls out;
  if (!is_cake(o.protocol)) return out;
  const double floor = *target.floor_y_m, height = cake_height_m(target, mat.radius_m);
  // Normal incidence: side walls as high as the cake, a top wall 10 H_inj above the surface (§7.1).
  // Random directions: side walls 10 cake heights high, the top wall there too (§7.2).
  const bool normal = o.protocol == ErosionProtocol::cake_normal;
  CakeWallOptions options;
  options.side_height_factor = normal ? 1.0 : 10.0;
  // Never lower than the highest start (injection region + 2r): a projectile must start out of contact.
  const double highest_start = floor + height + o.injection_m + 2.0 * mat.radius_m;
  options.top_wall_y_m = std::max(highest_start, normal ? floor + height + 10.0 * o.injection_m : floor + 10.0 * height);
  const CakeWalls box = cake_walls(target.position_m, floor, mat.radius_m, options);
  out.walls = box.walls;
  out.holding_walls = box.holding_walls;
  return out;
}

double cake_height_m(const TargetBody& cake, double radius_m) {
  return cake_bounds(cake, radius_m).top_y_m - *cake.floor_y_m;
}

double protocol_duration_s(const TargetBody& target, const ProjectileOptions& o) {
  switch (o.protocol) {
    case ErosionProtocol::cake_normal: return o.injection_m / o.speed_m_s + 1.2e-4;
    case ErosionProtocol::cake_random: return 3e-4 + o.injection_m / o.speed_m_s;
    case ErosionProtocol::aggregate: return 3e-4 + (o.injection_m + extent_of(target.position_m).outer_radius_m) / o.speed_m_s + 3e-5;
  }
  return 0.0;
}

}  // namespace dustagg
