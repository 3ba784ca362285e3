// What one contact, between two monomers or a monomer and a wall, books into the energy channels
// (physics.md §2.3, §2.4, §3.4, §4). Both engines book through these functions, so they add the same terms
// to the same channels.
#pragma once

#include "contact_interaction.hpp"
#include "state/energy.hpp"

namespace dustagg {
DUSTAGG_FORMULAS_BEGIN

// Energy the three springs lost, into their dissipated channels.
DUSTAGG_HD void add_spring_losses(EnergyLedger& e, const SpringEnergies& lost) {
  e.dissipated_rolling_J += lost.rolling_J, e.dissipated_sliding_J += lost.sliding_J, e.dissipated_twisting_J += lost.twisting_J;
}

// One evaluation: the elastic energies of the state it leaves, and what the damping and the inelastic
// limits of the springs removed during it.
DUSTAGG_HD void add_evaluation_energies(EnergyLedger& e, double potential_J, double damping_work_J,
                                        const SpringEnergies& elastic, const SpringEnergies& dissipated) {
  e.elastic_normal_J += potential_J;
  e.elastic_rolling_J += elastic.rolling_J, e.elastic_sliding_J += elastic.sliding_J, e.elastic_twisting_J += elastic.twisting_J;
  e.dissipated_damping_J += damping_work_J;
  add_spring_losses(e, dissipated);
}

// Breaking: the JKR potential at the pull-off point (contact_breaking_J), the damping's work in the last
// half-kick (broken_damping_work_J) and the springs' energy (broken_spring_loss) leave with the contact.
DUSTAGG_HD void add_breaking_energies(EnergyLedger& e, double breaking_J, double damping_work_J, const SpringEnergies& springs) {
  e.dissipated_contact_J += breaking_J;
  e.dissipated_damping_J += damping_work_J;
  add_spring_losses(e, springs);
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
