// The energy channels a pass reduces (physics.md §2.3, §2.4, §3.4, §4) as one value type summed with
// +=, and the engine's ledger of them, kept in device memory: a step books its sums there with tiny
// kernels and never waits for them; the host reads the ledger only when energies are asked for.
#pragma once

#include "host_copies.hpp"
#include "views.hpp"

#include "state/energy.hpp"

namespace dustagg::kernels {

// to += from, channel by channel, for any two of EnergyChannels and EnergyLedger (same field names).
template <class To, class From>
KOKKOS_INLINE_FUNCTION void add_channels(To& to, const From& from) {
  to.elastic_normal_J += from.elastic_normal_J, to.elastic_rolling_J += from.elastic_rolling_J;
  to.elastic_sliding_J += from.elastic_sliding_J, to.elastic_twisting_J += from.elastic_twisting_J;
  to.dissipated_damping_J += from.dissipated_damping_J, to.dissipated_rolling_J += from.dissipated_rolling_J;
  to.dissipated_sliding_J += from.dissipated_sliding_J, to.dissipated_twisting_J += from.dissipated_twisting_J;
  to.dissipated_contact_J += from.dissipated_contact_J;
}

// Elastic terms describe the state, dissipated ones accumulate (kinetic energy is reduced on request).
struct EnergyChannels {
  double elastic_normal_J = 0.0, elastic_rolling_J = 0.0, elastic_sliding_J = 0.0, elastic_twisting_J = 0.0;
  double dissipated_damping_J = 0.0, dissipated_rolling_J = 0.0, dissipated_sliding_J = 0.0, dissipated_twisting_J = 0.0;
  double dissipated_contact_J = 0.0;  // the JKR hysteresis of contacts made and broken

  KOKKOS_INLINE_FUNCTION EnergyChannels& operator+=(const EnergyChannels& o) {
    add_channels(*this, o);
    return *this;
  }
  // Kokkos 3 joins reduction values through volatile references.
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile EnergyChannels& o) volatile { add_channels(*this, o); }
};

}  // namespace dustagg::kernels

template <>
struct Kokkos::reduction_identity<dustagg::kernels::EnergyChannels> {
  KOKKOS_FORCEINLINE_FUNCTION static dustagg::kernels::EnergyChannels sum() { return {}; }
};

namespace dustagg::kernels {

// The ledger in the memory of Space, and the result of the last reduction booked into it.
template <class Space>
class DeviceLedger {
 public:
  using Value = ViewOf<Space, EnergyChannels>;
  using Reducer = Kokkos::Sum<EnergyChannels, typename Space::memory_space>;

  DeviceLedger() : booked_("energy_ledger"), sums_("energy_sums") {}

  // The reducer a pass reduces its channels with; book() then adds them to the ledger.
  Reducer sums() const { return Reducer(sums_); }

  // Adds the last reduction to the ledger; an evaluation of every contact (or wall) first replaces the
  // elastic channels, which describe its state.
  void book(bool replaces_elastic) const {
    const Value booked = booked_, sums = sums_;
    Kokkos::parallel_for(
        "dustagg::book_energies", Kokkos::RangePolicy<Space>(0, 1), KOKKOS_LAMBDA(const int) {
          EnergyChannels& e = booked();
          if (replaces_elastic) e.elastic_normal_J = e.elastic_rolling_J = e.elastic_sliding_J = e.elastic_twisting_J = 0.0;
          e += sums();
        });
  }

  void add_contact_J(double energy_J) const {
    const Value booked = booked_;
    Kokkos::parallel_for(
        "dustagg::book_contact_energy", Kokkos::RangePolicy<Space>(0, 1),
        KOKKOS_LAMBDA(const int) { booked().dissipated_contact_J += energy_J; });
  }

  // The ledger's channels (kinetic ones zero); a copy from the device.
  EnergyLedger read() const {
    auto host = host_copy(booked_);
    EnergyLedger out;
    add_channels(out, host());
    return out;
  }

  void write(const EnergyLedger& ledger) const {
    auto host = host_buffer(booked_);
    host() = EnergyChannels();
    add_channels(host(), ledger);
    Kokkos::deep_copy(booked_, host);
  }

 private:
  Value booked_, sums_;
};

}  // namespace dustagg::kernels
