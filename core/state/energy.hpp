// Energy by channel. Kinetic and elastic channels describe the current state; dissipated channels
// accumulate what the model has removed since the start. Their sum stays equal to the initial
// energy up to the integrator's error.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include "physics/shared_type.hpp"

namespace dustagg {

struct EnergyLedger {
  static constexpr int channel_count = 11;
  double kinetic_translational_J = 0.0;
  double kinetic_rotational_J = 0.0;
  double elastic_normal_J = 0.0;     // JKR potential, zero at contact radius 0
  double elastic_rolling_J = 0.0;
  double elastic_sliding_J = 0.0;
  double elastic_twisting_J = 0.0;
  double dissipated_damping_J = 0.0;
  double dissipated_rolling_J = 0.0;
  double dissipated_sliding_J = 0.0;
  double dissipated_twisting_J = 0.0;
  double dissipated_contact_J = 0.0;  // JKR hysteresis: -U booked at creation, +U at breaking

  // visit(name, the channel of each ledger...) for every channel, in the reporting order: the one list
  // of the channels, for reports, files, sums and the kernels' reductions (const and volatile ledgers too).
  template <class Visit, class... Ledgers>
  DUSTAGG_SHARED_HD static void for_each_channel(const Visit& visit, Ledgers&... ledgers) {
    visit("kinetic_translational", ledgers.kinetic_translational_J...);
    visit("kinetic_rotational", ledgers.kinetic_rotational_J...);
    visit("elastic_normal", ledgers.elastic_normal_J...);
    visit("elastic_rolling", ledgers.elastic_rolling_J...);
    visit("elastic_sliding", ledgers.elastic_sliding_J...);
    visit("elastic_twisting", ledgers.elastic_twisting_J...);
    visit("dissipated_damping", ledgers.dissipated_damping_J...);
    visit("dissipated_rolling", ledgers.dissipated_rolling_J...);
    visit("dissipated_sliding", ledgers.dissipated_sliding_J...);
    visit("dissipated_twisting", ledgers.dissipated_twisting_J...);
    visit("dissipated_contact", ledgers.dissipated_contact_J...);
  }

  // Every channel with its name, in the reporting order.
  std::array<std::pair<const char*, double>, channel_count> channels() const {
    std::array<std::pair<const char*, double>, channel_count> named;
    int k = 0;
    for_each_channel([&](const char* name, double value) { named[k++] = {name, value}; }, *this);
    return named;
  }
  double kinetic() const { return kinetic_translational_J + kinetic_rotational_J; }
  double elastic() const { return elastic_normal_J + elastic_rolling_J + elastic_sliding_J + elastic_twisting_J; }
  double dissipated() const {
    return dissipated_damping_J + dissipated_rolling_J + dissipated_sliding_J + dissipated_twisting_J +
           dissipated_contact_J;
  }
  double total() const { return kinetic() + elastic() + dissipated(); }

  // The elastic channels describe the contacts' state: an evaluation of every contact replaces them.
  DUSTAGG_SHARED_HD void clear_elastic() {
    elastic_normal_J = elastic_rolling_J = elastic_sliding_J = elastic_twisting_J = 0.0;
  }

  DUSTAGG_SHARED_HD EnergyLedger& operator+=(const EnergyLedger& o) {
    for_each_channel([](const char*, double& mine, double theirs) { mine += theirs; }, *this, o);
    return *this;
  }
  // Kokkos 3 joins the values of a reduction through volatile references.
  DUSTAGG_SHARED_HD void operator+=(const volatile EnergyLedger& o) volatile {
    for_each_channel([](const char*, volatile double& mine, double theirs) { mine += theirs; }, *this, o);
  }
};
// Every field is a channel that for_each_channel lists (counted here; named in test_energy_ledger).
static_assert(sizeof(EnergyLedger) == EnergyLedger::channel_count * sizeof(double), "a channel is missing from the count");

// The channels of several ledgers added in order (an engine's particle groups: its whole ledger).
inline EnergyLedger sum_of(const std::vector<EnergyLedger>& ledgers) {
  EnergyLedger total;
  for (const EnergyLedger& ledger : ledgers) total += ledger;
  return total;
}

}  // namespace dustagg
