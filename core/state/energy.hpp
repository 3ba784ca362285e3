// Energy by channel. Kinetic and elastic channels describe the current state; dissipated channels
// accumulate what the model has removed since the start. Their sum stays equal to the initial
// energy up to the integrator's error.
#pragma once

#include <array>
#include <utility>
#include <vector>

namespace dustagg {

struct EnergyLedger {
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

  // Every channel with its name, for reports; the order is the reporting order.
  std::array<std::pair<const char*, double>, 11> channels() const {
    return {{{"kinetic_translational", kinetic_translational_J},
             {"kinetic_rotational", kinetic_rotational_J},
             {"elastic_normal", elastic_normal_J},
             {"elastic_rolling", elastic_rolling_J},
             {"elastic_sliding", elastic_sliding_J},
             {"elastic_twisting", elastic_twisting_J},
             {"dissipated_damping", dissipated_damping_J},
             {"dissipated_rolling", dissipated_rolling_J},
             {"dissipated_sliding", dissipated_sliding_J},
             {"dissipated_twisting", dissipated_twisting_J},
             {"dissipated_contact", dissipated_contact_J}}};
  }
  double kinetic() const { return kinetic_translational_J + kinetic_rotational_J; }
  double elastic() const { return elastic_normal_J + elastic_rolling_J + elastic_sliding_J + elastic_twisting_J; }
  double dissipated() const {
    return dissipated_damping_J + dissipated_rolling_J + dissipated_sliding_J + dissipated_twisting_J +
           dissipated_contact_J;
  }
  double total() const { return kinetic() + elastic() + dissipated(); }

  EnergyLedger& operator+=(const EnergyLedger& o) {
    kinetic_translational_J += o.kinetic_translational_J, kinetic_rotational_J += o.kinetic_rotational_J;
    elastic_normal_J += o.elastic_normal_J, elastic_rolling_J += o.elastic_rolling_J;
    elastic_sliding_J += o.elastic_sliding_J, elastic_twisting_J += o.elastic_twisting_J;
    dissipated_damping_J += o.dissipated_damping_J, dissipated_rolling_J += o.dissipated_rolling_J;
    dissipated_sliding_J += o.dissipated_sliding_J, dissipated_twisting_J += o.dissipated_twisting_J;
    dissipated_contact_J += o.dissipated_contact_J;
    return *this;
  }
};

// The channels of several ledgers added in order (an engine's particle groups: its whole ledger).
inline EnergyLedger sum_of(const std::vector<EnergyLedger>& ledgers) {
  EnergyLedger total;
  for (const EnergyLedger& ledger : ledgers) total += ledger;
  return total;
}

}  // namespace dustagg
