// Monomer-wall contacts (physics.md §7.2): the same JKR, damping, rolling, sliding and twisting laws
// with the sphere-wall ContactLaw (reduced radius R = r), against an infinite plane.
//
// The wall is a plane with unit normal nw pointing to the side where the monomer is. The monomer
// touches it when its centre is closer than r: compression delta = r - h, h = (x - p_wall) . nw.
// The wall does not rotate, so its contact pointer is +nw for ever; a wall contact stores the
// monomer's pointer n1 (towards the wall at creation) and an anchor: the point x + r n1 at creation,
// moving with the wall. Sliding is the tangential offset of the monomer's contact point from the anchor.
#pragma once

#include "contact_law.hpp"
#include "portability.hpp"
#include "tangential.hpp"

namespace dustagg {

DUSTAGG_FORMULAS_BEGIN
// Compression of a monomer of radius r whose centre is at height h above the wall plane.
DUSTAGG_HD double wall_compression(double radius_m, double height_m) { return radius_m - height_m; }

// Rolling displacement on a wall, xi_r = R (n1 + nw) with R = r.
DUSTAGG_HD Vec3 wall_rolling_displacement(const ContactLaw& wall_law, const Vec3& n1, const Vec3& nw) {
  return wall_law.reduced_radius_m * (n1 + nw);
}

// Sliding displacement on a wall: the part of (x + r n1 - anchor) parallel to the plane.
DUSTAGG_HD Vec3 wall_sliding_displacement(double radius_m, const Vec3& x, const Vec3& n1, const Vec3& anchor,
                                          const Vec3& nw) {
  const Vec3 offset = x + radius_m * n1 - anchor;
  return offset - offset.dot(nw) * nw;
}

// Inelastic sliding on a wall: the anchor follows the monomer so that |xi_s| = xi_s,crit exactly.
DUSTAGG_HD double apply_inelastic_wall_sliding(const ContactLaw& wall_law, double radius_m, const Vec3& x,
                                               const Vec3& n1, Vec3& anchor, const Vec3& nw) {
  const Vec3 xi = wall_sliding_displacement(radius_m, x, n1, anchor, nw);
  const double length = xi.norm();
  if (!(length > wall_law.xi_slide_crit_m)) return 0.0;
  anchor += (1.0 - wall_law.xi_slide_crit_m / length) * xi;
  return clamp_dissipation(wall_law.k_slide_N_m, length, wall_law.xi_slide_crit_m);
}

// Inelastic rolling on a wall: the whole excess goes to the monomer's pointer (the wall's is fixed).
DUSTAGG_HD double apply_inelastic_wall_rolling(const ContactLaw& wall_law, Vec3& n1, const Vec3& nw) {
  const Vec3 xi = wall_rolling_displacement(wall_law, n1, nw);
  const double length = xi.norm();
  if (!(length > wall_law.xi_roll_crit_m)) return 0.0;
  const Vec3 excess = (1.0 - wall_law.xi_roll_crit_m / length) * xi;
  n1 = (n1 - pointer_shift_factor(n1, excess) * excess / wall_law.reduced_radius_m).normalized();
  const double length_after = wall_rolling_displacement(wall_law, n1, nw).norm();
  return clamp_dissipation(wall_law.k_roll_N_m, length, length_after);
}
DUSTAGG_FORMULAS_END

struct WallForceTorque {
  Vec3 force;
  Vec3 torque;
};

DUSTAGG_FORMULAS_BEGIN
// Sliding on a wall: F = -k_s xi_s at the contact point x + r n1, so tau = r n1 x F.
DUSTAGG_HD WallForceTorque wall_sliding_force_torque(const ContactLaw& wall_law, double radius_m,
                                                     const Vec3& xi_s, const Vec3& n1) {
  WallForceTorque out;
  out.force = -wall_law.k_slide_N_m * xi_s;
  out.torque = radius_m * n1.cross(out.force);
  return out;
}

// Rolling torque on a wall, tau = -k_r R^2 (n1 x nw).
DUSTAGG_HD Vec3 wall_rolling_torque(const ContactLaw& wall_law, const Vec3& n1, const Vec3& nw) {
  return -wall_law.k_roll_N_m * wall_law.reduced_radius_m * wall_law.reduced_radius_m * n1.cross(nw);
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
