// Normal damping models (physics.md §4). v_delta is the rate of compression, positive while the
// surfaces approach, so every damping force opposes the relative normal motion.
#pragma once

#include "contact_law.hpp"
#include "portability.hpp"

namespace dustagg {

enum class DampingModel { viscoelastic, constant, none };

DUSTAGG_FORMULAS_BEGIN
// Viscoelastic damping of Krijt et al. (2013), the paper's Eq. (1): F = C_vis a v_delta.
template <class T>
DUSTAGG_HD T viscoelastic_damping_force(const ContactLaw& law, const T& a, const T& v_delta) {
  return law.viscoelastic_C_kg_m_s * a * v_delta;
}

// Weak constant normal damping of Seizinger et al. (2012): F = kappa v_delta.
template <class T>
DUSTAGG_HD T constant_damping_force(const ContactLaw& law, const T& v_delta) {
  return law.constant_damping_kg_s * v_delta;
}

template <class T>
DUSTAGG_HD T normal_damping_force(DampingModel model, const ContactLaw& law, const T& a, const T& v_delta) {
  switch (model) {
    case DampingModel::viscoelastic: return viscoelastic_damping_force(law, a, v_delta);
    case DampingModel::constant: return constant_damping_force(law, v_delta);
    case DampingModel::none: break;
  }
  return T(0.0);
}
DUSTAGG_FORMULAS_END

}  // namespace dustagg
