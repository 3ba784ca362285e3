// JKR normal interaction (physics.md §2): contact radius, force, potential, make/break rules.
#pragma once

#include "contact_law.hpp"
#include "portability.hpp"

namespace dustagg {

DUSTAGG_FORMULAS_BEGIN
// Compression delta(a) = a^2/R - (2/3) a0^(3/2) a^(1/2) / R  (physics.md §2.2).
DUSTAGG_HD double jkr_compression(const ContactLaw& law, double a) {
  return (a * a - (2.0 / 3.0) * law.a0_32 * math::sqrt(a)) / law.reduced_radius_m;
}

// Contact radius on the stable JKR branch for a compression delta >= -delta_c (clamped there).
// Solves x^4 - (2/3) a0^(3/2) x - R delta = 0 for x = sqrt(a) by Newton's method. The start value
// x0 = sqrt(a_break + c2 sqrt(delta + delta_c)) follows the square-root shape of a(delta) near
// breaking, where d(delta)/da -> 0 and a plain start converges only linearly. With
// law.newton_iterations > 0 exactly that many steps are taken (bench/accuracy measures the trade).
// Otherwise the iteration stops as soon as the error left after a step is below round-off: Newton's
// error after a step s is f''/(2 f') s^2 = 6 x^2 s^2 / f'(x), so no extra step is spent confirming it.
// Written for a batch of lanes too: a lane stops where the scalar iteration stops (its `active` mask
// goes false), and the iteration ends when every lane has stopped.
template <class T>
DUSTAGG_HD T jkr_contact_radius(const ContactLaw& law, const T& delta) {
  const int max_iterations = law.newton_iterations > 0 ? law.newton_iterations : 20;
  const double relative_tolerance = law.newton_iterations > 0 ? 0.0 : 1e-16;
  const T d = math::fmax(delta, -law.delta_c_m);
  const double a0_32 = law.a0_32;
  const T r_delta = law.reduced_radius_m * d;
  T x = math::sqrt(law.a_break_m + law.newton_start_c2 * math::sqrt(d + law.delta_c_m));
  auto active = all_lanes(x);
  for (int it = 0; it < max_iterations && any(active); ++it) {
    const T x3 = x * x * x;
    const T slope = 4.0 * x3 - (2.0 / 3.0) * a0_32;
    // At the breaking point the slope vanishes together with the residual: x is already the root
    // (to round-off), and dividing two round-off-sized numbers would only lose it.
    active = active && slope > 1e-12 * x3;
    const T x_new = (3.0 * x3 * x + r_delta) / slope;
    const T step = x_new - x;
    const auto converged = 6.0 * x * x * step * step < relative_tolerance * x_new * slope;
    x = select(active, x_new, x);
    active = active && !converged;
  }
  return x * x;
}

// Normal force, positive = repulsive: F = 4 F_c [(a/a0)^3 - (a/a0)^(3/2)]  (physics.md §2.1).
template <class T>
DUSTAGG_HD T jkr_normal_force(const ContactLaw& law, const T& a) {
  const T u = a / law.a0_m;
  return 4.0 * law.pull_off_force_N * (u * u * u - u * math::sqrt(u));
}

// Elastic potential, zero at a = 0: U = 4 6^(1/3) F_c delta_c [(4/5)u^5 - (4/3)u^(7/2) + (1/3)u^2]
// (physics.md §2.3); dU/d(delta) = F.
template <class T>
DUSTAGG_HD T jkr_potential(const ContactLaw& law, const T& a) {
  const T u = a / law.a0_m;
  const T u2 = u * u;
  return law.potential_scale_J * ((4.0 / 5.0) * u2 * u2 * u - (4.0 / 3.0) * u2 * u * math::sqrt(u) + (1.0 / 3.0) * u2);
}

// A contact forms when two free surfaces touch (delta > 0) and breaks beyond the pull-off
// extension (delta < -delta_c), physics.md §2.4. Between them the contact keeps its history.
DUSTAGG_HD bool jkr_contact_forms(double delta) { return delta > 0.0; }
DUSTAGG_HD bool jkr_contact_breaks(const ContactLaw& law, double delta) { return delta < -law.delta_c_m; }
DUSTAGG_FORMULAS_END

}  // namespace dustagg
