// One monomer's contact with one wall for one step (physics.md §7.2): creation, breaking with its
// energy bookkeeping, and the force, torque and energies of a contact, assembled from wall.hpp, jkr.hpp
// and damping.hpp with the sphere-wall law. Both engines call wall_contact_step for every particle and
// wall, in wall order, after the particle-particle forces, so they evaluate the same expressions.
#pragma once

#include "contact_energies.hpp"
#include "contact_interaction.hpp"
#include "wall.hpp"

namespace dustagg {

// An infinite plane through point_m with unit normal pointing into the box. It acts only on monomers
// whose centre lies at or below top_y_m (side walls as high as the cake, physics.md §7.1).
struct Wall {
  Vec3 point_m = Vec3::Zero();
  Vec3 normal = Vec3::UnitY();
  double top_y_m = 1e300;
};

// A monomer's contact history with one wall; one per (particle, wall), inactive when not touching.
struct WallContact {
  int active = 0;
  int is_new = 0;                          // created in this step: damping rate counted from 0 (§4a)
  Vec3 pointer_body = Vec3::Zero();        // n1 in the monomer's body frame (towards the wall at creation)
  Vec3 anchor_m = Vec3::Zero();            // sliding anchor on the wall (wall.hpp)
  double twist_rad = 0.0;
  double compression_m = 0.0;              // delta of the last evaluation
  double damping_force_old_N = 0.0;
  SpringEnergies springs_old;
};

struct WallStepResult {
  Vec3 force_N = Vec3::Zero(), torque_Nm = Vec3::Zero();
  double potential_J = 0.0;           // JKR potential of the contact after this step
  SpringEnergies elastic;             // its spring energies
  SpringEnergies dissipated;          // inelastic limits, and the springs of a broken contact
  double damping_work_J = 0.0;
  double contact_J = 0.0;             // -U(0) at creation, +U(a_break) at breaking (§2.4)
};

DUSTAGG_FORMULAS_BEGIN
// Rolling, sliding and twisting against the wall, which neither moves nor turns: the same order as
// tangential_interaction (sliding, then rolling corrections; twisting clamp).
DUSTAGG_HD TangentialInteraction wall_tangential(const ContactLaw& law, TangentialSwitches fx, double radius_m,
                                                 double inertia_kg_m2, double dt_s, const Vec3& nw, const Vec3& x,
                                                 const Quat& q, const Vec3& omega, const Vec3& torque_old,
                                                 bool first_evaluation, WallContact& c) {
  TangentialInteraction out;
  Vec3 n1 = rotate(q, c.pointer_body);
  if (!first_evaluation) {
    if (fx.sliding) out.dissipated.sliding_J = apply_inelastic_wall_sliding(law, radius_m, x, n1, c.anchor_m, nw);
    if (fx.rolling) {
      const Vec3 n1_before = n1;
      out.dissipated.rolling_J = apply_inelastic_wall_rolling(law, n1, nw);
      if (out.dissipated.rolling_J > 0.0) {
        c.pointer_body = rotate(q.conjugate(), n1);
        // The wall's pointer cannot take half of the correction as a partner monomer's does, so the
        // anchor moves with the contact point: rolling slip leaves the sliding spring as it was.
        c.anchor_m += radius_m * (n1 - n1_before);
      }
    }
  }
  if (fx.sliding) {
    const Vec3 xi = wall_sliding_displacement(radius_m, x, n1, c.anchor_m, nw);
    const WallForceTorque s = wall_sliding_force_torque(law, radius_m, xi, n1);
    out.force_i = s.force;
    out.torque_i = s.torque;
    out.elastic.sliding_J = spring_energy(law.k_slide_N_m, xi.squaredNorm());
  }
  if (fx.rolling) {
    out.torque_i += wall_rolling_torque(law, n1, nw);
    out.elastic.rolling_J = spring_energy(law.k_roll_N_m, wall_rolling_displacement(law, n1, nw).squaredNorm());
  }
  if (fx.twisting) {
    if (!first_evaluation) {
      const Vec3 wall_still = Vec3::Zero();  // the wall neither turns nor feels a torque
      c.twist_rad += twisting_increment(dt_s, inertia_kg_m2, omega, wall_still, torque_old, wall_still, nw, nw);
      out.dissipated.twisting_J = apply_inelastic_twisting(law, c.twist_rad);
    }
    out.torque_i += twisting_torque(law, c.twist_rad, nw);
    out.elastic.twisting_J = spring_energy(law.k_twist_Nm_rad, c.twist_rad * c.twist_rad);
  }
  return out;
}
DUSTAGG_FORMULAS_END

struct WallMotion {
  Vec3 x, x_old;      // centre now and at the start of the step
  Quat q;
  Vec3 omega, torque_old;
};

DUSTAGG_FORMULAS_BEGIN
// Whether wall_contact_step can do anything for a particle at x and this wall: act on a contact, or
// make one with a particle that touches the wall within its reach. Otherwise it returns nothing and
// changes nothing, and an engine may skip it (most monomers of a cake are far from every wall).
// A wall is touched from its front only: the centre closer than r on the side its normal points to
// (physics.md §7). A monomer that left the box over a side wall's top and comes down behind it never
// meets it; taken as a contact it would be an overlap of microns and blow the run up (issue 19).
DUSTAGG_HD bool wall_contact_may_act(double radius_m, const Wall& wall, const Vec3& x, bool active) {
  const double height_m = (x - wall.point_m).dot(wall.normal);
  return active || (height_m > 0.0 && wall_compression(radius_m, height_m) > 0.0 && x.y() <= wall.top_y_m);
}

// The whole step of one monomer-wall pair. first_evaluation: the engine's construction, where touching
// monomers start in contact with delta_old = delta (§10.6) and nothing is booked.
DUSTAGG_HD WallStepResult wall_contact_step(const ContactLaw& law, DampingModel damping_model, TangentialSwitches fx,
                                            double radius_m, double inertia_kg_m2, double dt_s, const Wall& wall,
                                            const WallMotion& m, bool first_evaluation, WallContact& c) {
  WallStepResult out;
  const Vec3& nw = wall.normal;
  const double compression = wall_compression(radius_m, (m.x - wall.point_m).dot(nw));
  const bool within_reach = m.x.y() <= wall.top_y_m;
  const bool any_tangential = fx.rolling || fx.sliding || fx.twisting;
  if (c.active && (jkr_contact_breaks(law, compression) || !within_reach)) {
    // As for monomer pairs (§2.4 and broken_spring_loss): the potential at pull-off, the damping
    // force's last half-kick, and the springs' energy leave with the contact.
    out.contact_J = contact_breaking_J(law);
    out.damping_work_J = broken_damping_work_J(c.damping_force_old_N, compression, c.compression_m);
    if (any_tangential) {
      WallContact at_end = c;
      out.dissipated = broken_spring_loss(c.springs_old, wall_tangential(law, fx, radius_m, inertia_kg_m2, dt_s, nw, m.x,
                                                                         m.q, m.omega, m.torque_old, false, at_end));
    }
    c = WallContact();
    return out;
  }
  if (!c.active) {
    if (!wall_contact_may_act(radius_m, wall, m.x, false)) return out;
    c.active = 1;
    c.is_new = first_evaluation ? 0 : 1;
    c.pointer_body = initial_pointer_body(m.q, -nw);
    c.anchor_m = m.x - radius_m * nw;
    c.twist_rad = 0.0;
    c.compression_m = first_evaluation ? compression : wall_compression(radius_m, (m.x_old - wall.point_m).dot(nw));
    c.damping_force_old_N = 0.0;
    c.springs_old = SpringEnergies();
    if (!first_evaluation) out.contact_J = contact_making_J(law);
  }
  const NormalInteraction nrm = normal_interaction(law, damping_model, dt_s, compression, c.compression_m, c.is_new != 0,
                                                   c.damping_force_old_N);
  out.force_N = nrm.force_N * nw;
  out.potential_J = nrm.potential_J;
  out.damping_work_J = nrm.damping_work_J;
  if (any_tangential) {
    const TangentialInteraction t = wall_tangential(law, fx, radius_m, inertia_kg_m2, dt_s, nw, m.x, m.q, m.omega,
                                                    m.torque_old, first_evaluation, c);
    out.force_N += t.force_i;
    out.torque_Nm = t.torque_i;
    out.elastic = t.elastic;
    out.dissipated = t.dissipated;
  }
  c.compression_m = compression;
  c.is_new = 0;
  c.damping_force_old_N = nrm.damping_N;
  c.springs_old = out.elastic;
  return out;
}

// Adds a wall step's energy terms to e, so that both engines book wall contacts alike.
DUSTAGG_HD void add_wall_step_energies(EnergyLedger& e, const WallStepResult& r) {
  add_evaluation_energies(e, r.potential_J, r.damping_work_J, r.elastic, r.dissipated);
  e.dissipated_contact_J += r.contact_J;
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
