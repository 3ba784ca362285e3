// The energy channels one force evaluation reduces (physics.md §2.3, §3.4, §4) and how they are
// booked into the engine's ledger: elastic terms describe the state, dissipated ones accumulate.
#pragma once

#include "state/energy.hpp"

namespace dustagg::kernels {

enum Channel { e_normal, e_rolling, e_sliding, e_twisting, d_damping, d_rolling, d_sliding, d_twisting, n_channels };
// Walls also book the hysteresis of their contacts' creation and breaking, in one more channel.
inline constexpr int d_contact = n_channels, n_wall_channels = n_channels + 1;

// The eight channels of one evaluation, as the references a reduction lambda receives.
struct Channels {
  double &e_n, &e_r, &e_s, &e_t, &d_d, &d_r, &d_s, &d_t;
};

inline void book(EnergyLedger& ledger, const double* sums, double contact_J) {
  ledger.elastic_normal_J += sums[e_normal];
  ledger.elastic_rolling_J += sums[e_rolling];
  ledger.elastic_sliding_J += sums[e_sliding];
  ledger.elastic_twisting_J += sums[e_twisting];
  ledger.dissipated_damping_J += sums[d_damping];
  ledger.dissipated_rolling_J += sums[d_rolling];
  ledger.dissipated_sliding_J += sums[d_sliding];
  ledger.dissipated_twisting_J += sums[d_twisting];
  ledger.dissipated_contact_J += contact_J;
}

}  // namespace dustagg::kernels
