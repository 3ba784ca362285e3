// Ballistic cluster-cluster aggregation of equal copies (physics.md §6.4, §10.10): a cluster and a
// randomly rotated copy of it collide along a random direction with a random impact parameter and
// stick where they first touch, doubling the monomer count each generation.
#include <algorithm>
#include <cmath>

#include "generators/generator_detail.hpp"

namespace dustagg::detail {
namespace {


double outer_radius(const std::vector<Vec3>& x) {
  double r = 0.0;
  for (const Vec3& p : x) r = std::max(r, p.norm());
  return r;
}

}  // namespace

Sample cluster_cluster_aggregation(const GeneratorOptions& o, const Geometry& g, Random& rng) {
  std::vector<Vec3> cluster{Vec3::Zero()};
  while (static_cast<std::int64_t>(cluster.size()) < o.n) {
    const double radius = outer_radius(cluster);
    SpatialHash target(2.0 * g.d_eq_m);
    for (std::size_t i = 0; i < cluster.size(); ++i) target.insert(static_cast<int>(i), cluster[i]);
    const Quat turn = rng.rotation();
    std::vector<Vec3> copy;
    for (const Vec3& p : cluster) copy.push_back(turn * p);
    // The bounding sphere a moving monomer must pass through to touch the target.
    const double reach = radius + g.d_eq_m;
    for (;;) {
      const Vec3 d = rng.direction();
      const Vec3 offset = std::sqrt(rng.uniform()) * (2.0 * radius + g.d_eq_m) * rng.perpendicular(d);
      const Vec3 start = -(2.0 * radius + 2.0 * g.d_eq_m) * d + offset;
      std::optional<SpatialHash::Hit> first;
      for (const Vec3& q : copy) {
        const Vec3 from = start + q;
        // Only the part of the path inside the target's bounding sphere can hit anything.
        const double a = -from.dot(d), disc = a * a - from.squaredNorm() + reach * reach;
        if (disc <= 0.0) continue;
        const double enter = std::max(0.0, a - std::sqrt(disc)), leave = a + std::sqrt(disc);
        if (leave < 0.0 || (first && enter > first->t)) continue;
        if (auto hit = target.first_hit(from + enter * d, d, g.d_eq_m, leave - enter)) {
          hit->t += enter;
          if (!first || hit->t < first->t) first = hit;
        }
      }
      if (!first) continue;  // missed: draw a new direction and impact parameter
      // Joined clusters must touch only at d_eq (force-free); otherwise draw a new approach.
      SpatialHash contacts(4.0 * g.radius_m);
      for (std::size_t i = 0; i < cluster.size(); ++i) contacts.insert(static_cast<int>(i), cluster[i]);
      bool clean = true;
      for (const Vec3& q : copy) clean = clean && equilibrium_position(contacts, g, start + q + first->t * d);
      if (!clean) continue;
      for (const Vec3& q : copy) cluster.push_back(start + q + first->t * d);
      break;
    }
    const Vec3 com = centre_of_mass(cluster);
    for (Vec3& p : cluster) p -= com;
  }
  Sample sample;
  sample.position_m = std::move(cluster);
  return sample;
}

}  // namespace dustagg::detail
