// Ballistic particle-cluster aggregation (physics.md §6.2, §6.3): pca (paths through the centre),
// bpca (textbook, random impact parameter), bam1 and bam2 (one or two migrations after the hit).
#include <algorithm>
#include <cmath>

#include "generators/generator_detail.hpp"

namespace dustagg::detail {
namespace {

// Points at distance d_eq from both a and b: a circle (centre, radius, axis), sampled at 64 angles
// from a random in-plane orientation.
void circle_candidates(const Vec3& a, const Vec3& b, const Geometry& g, Random& rng, std::vector<Vec3>& out) {
  const Vec3 axis = (b - a).normalized();
  const double half = 0.5 * (b - a).norm();
  const double rho2 = g.d_eq_m * g.d_eq_m - half * half;
  if (rho2 <= 0.0) return;
  const Vec3 e1 = rng.perpendicular(axis), e2 = axis.cross(e1);
  const Vec3 centre = 0.5 * (a + b);
  const double rho = std::sqrt(rho2);
  for (int k = 0; k < 64; ++k) {
    const double phi = 2.0 * math::pi() * k / 64.0;
    out.push_back(centre + rho * (std::cos(phi) * e1 + std::sin(phi) * e2));
  }
}

// The (up to two) points at distance d_eq from a, b and c (trilateration).
void triple_candidates(const Vec3& a, const Vec3& b, const Vec3& c, const Geometry& g, std::vector<Vec3>& out) {
  const Vec3 ab = b - a, ac = c - a;
  const Vec3 normal = ab.cross(ac);
  const double n2 = normal.squaredNorm();
  if (n2 < 1e-30 * ab.squaredNorm() * ac.squaredNorm()) return;  // collinear
  // Centre of the circle through a, b, c in their plane; the points lie on the normal through it.
  const Vec3 centre = a + (ac.squaredNorm() * normal.cross(ab) + ab.squaredNorm() * ac.cross(normal)) / (2.0 * n2);
  const double h2 = g.d_eq_m * g.d_eq_m - (centre - a).squaredNorm();
  if (h2 < 0.0) return;
  const Vec3 offset = std::sqrt(h2) * normal / std::sqrt(n2);
  out.push_back(centre + offset);
  out.push_back(centre - offset);
}

// Shen et al. (2008) migration from the hit position: returns the chosen valid candidate, if any.
// `paths` (cells of 2 d_eq) finds the partners; `contacts` (cells of 4r: a query of radius 2r looks
// at most at 8 cells) checks the candidates, the inner loop.
std::optional<Vec3> migrate(const SpatialHash& paths, const SpatialHash& contacts, const Geometry& g, Random& rng,
                            int hit, const Vec3& default_position, bool double_migration, MigrationChoice choice) {
  const std::vector<Vec3>& x = paths.points();
  std::vector<int> partners;
  paths.neighbours(x[hit], 2.0 * g.d_eq_m, partners);
  partners.erase(std::remove(partners.begin(), partners.end(), hit), partners.end());
  std::sort(partners.begin(), partners.end());
  if (rng.chance(0.5)) std::reverse(partners.begin(), partners.end());
  // Candidates are generated partner by partner and checked as they come: with the random rule the
  // first valid one is taken, so most are never built.
  std::optional<Vec3> best;
  double best_score = 0.0;
  std::vector<Vec3> candidates;
  for (std::size_t a = 0; a < partners.size(); ++a) {
    candidates.clear();
    if (!double_migration) circle_candidates(x[hit], x[partners[a]], g, rng, candidates);
    else
      for (std::size_t b = 0; b < partners.size(); ++b)
        if (a != b) triple_candidates(x[hit], x[partners[a]], x[partners[b]], g, candidates);
    for (const Vec3& p : candidates) {
      if (!equilibrium_position(contacts, g, p)) continue;
      if (choice == MigrationChoice::random) return p;  // the first valid one in random order
      const double score = choice == MigrationChoice::closest ? (p - default_position).squaredNorm() : p.squaredNorm();
      if (!best || score < best_score) best = p, best_score = score;
    }
  }
  return best;
}

}  // namespace

Sample particle_cluster_aggregation(const GeneratorOptions& o, const Geometry& g, Random& rng) {
  const bool through_centre = o.kind != "bpca";
  const double p_migrate = (o.kind == "bam1" || o.kind == "bam2") ? 1.0 : 0.0;
  const double p_double = o.kind == "bam2" ? 1.0 : 0.0;
  Sample sample;
  SpatialHash hash(2.0 * g.d_eq_m), contacts(4.0 * g.radius_m);
  const auto add = [&](const Vec3& p) {
    hash.insert(static_cast<int>(sample.position_m.size()), p);
    contacts.insert(static_cast<int>(sample.position_m.size()), p);
    sample.position_m.push_back(p);
  };
  add(Vec3::Zero());
  double outer = 0.0;  // R_out: largest |x| so far
  while (static_cast<std::int64_t>(sample.position_m.size()) < o.n) {
    const Vec3 d = rng.direction();
    Vec3 start = -(outer + 4.0 * g.radius_m) * d;
    if (!through_centre) start += std::sqrt(rng.uniform()) * (outer + g.d_eq_m) * rng.perpendicular(d);
    const auto hit = hash.first_hit(start, d, g.d_eq_m, 2.0 * (outer + 4.0 * g.radius_m));
    if (!hit) continue;  // only bpca can miss; draw a new path
    Vec3 p = start + hit->t * d;
    const std::size_t n = sample.position_m.size();
    if (n >= 2 && rng.chance(p_migrate)) {
      const bool twice = n >= 4 && rng.chance(p_double);
      if (auto moved = migrate(hash, contacts, g, rng, hit->index, p, twice, o.migration)) p = *moved;
    }
    // A hit-and-stick place that grazes another monomer off d_eq would not be force-free: new path.
    if (!equilibrium_position(contacts, g, p)) continue;
    add(p);
    outer = std::max(outer, p.norm());
  }
  return sample;
}

}  // namespace dustagg::detail
