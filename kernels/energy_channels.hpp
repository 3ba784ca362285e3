// The energy channels a pass sums (physics.md §2.3, §2.4, §3.4, §4) as one value type added with +=,
// and the engine's ledgers of them, one per particle group (ensemble member), kept in device memory: a
// step books its sums there with tiny kernels and never waits for them; the host reads the ledgers only
// when energies are asked for.
#pragma once

#include "host_copies.hpp"
#include "views.hpp"

#include <Kokkos_ScatterView.hpp>
#include <utility>
#include <vector>

#include "state/energy.hpp"

namespace dustagg::kernels {

// to += from, channel by channel, for any two of EnergyChannels and EnergyLedger (same field names).
template <class To, class From>
KOKKOS_INLINE_FUNCTION void add_channels(To& to, const From& from) {
  to.kinetic_translational_J += from.kinetic_translational_J, to.kinetic_rotational_J += from.kinetic_rotational_J;
  to.elastic_normal_J += from.elastic_normal_J, to.elastic_rolling_J += from.elastic_rolling_J;
  to.elastic_sliding_J += from.elastic_sliding_J, to.elastic_twisting_J += from.elastic_twisting_J;
  to.dissipated_damping_J += from.dissipated_damping_J, to.dissipated_rolling_J += from.dissipated_rolling_J;
  to.dissipated_sliding_J += from.dissipated_sliding_J, to.dissipated_twisting_J += from.dissipated_twisting_J;
  to.dissipated_contact_J += from.dissipated_contact_J;
}

// Elastic terms describe the state, dissipated ones accumulate, kinetic ones are summed on request.
struct EnergyChannels {
  static constexpr int count = 11;
  double kinetic_translational_J = 0.0, kinetic_rotational_J = 0.0;
  double elastic_normal_J = 0.0, elastic_rolling_J = 0.0, elastic_sliding_J = 0.0, elastic_twisting_J = 0.0;
  double dissipated_damping_J = 0.0, dissipated_rolling_J = 0.0, dissipated_sliding_J = 0.0, dissipated_twisting_J = 0.0;
  double dissipated_contact_J = 0.0;  // the JKR hysteresis of contacts made and broken

  KOKKOS_INLINE_FUNCTION EnergyChannels& operator+=(const EnergyChannels& o) {
    add_channels(*this, o);
    return *this;
  }
  // Kokkos 3 joins reduction values through volatile references.
  KOKKOS_INLINE_FUNCTION void operator+=(const volatile EnergyChannels& o) volatile { add_channels(*this, o); }

  // f(k, channel) for every channel, k in 0 ... count - 1 in the order of EnergyLedger::channels().
  template <class Channels, class F>
  KOKKOS_INLINE_FUNCTION static void for_each(Channels& e, const F& f) {
    f(0, e.kinetic_translational_J), f(1, e.kinetic_rotational_J), f(2, e.elastic_normal_J), f(3, e.elastic_rolling_J);
    f(4, e.elastic_sliding_J), f(5, e.elastic_twisting_J), f(6, e.dissipated_damping_J), f(7, e.dissipated_rolling_J);
    f(8, e.dissipated_sliding_J), f(9, e.dissipated_twisting_J), f(10, e.dissipated_contact_J);
  }
};

}  // namespace dustagg::kernels

template <>
struct Kokkos::reduction_identity<dustagg::kernels::EnergyChannels> {
  KOKKOS_FORCEINLINE_FUNCTION static dustagg::kernels::EnergyChannels sum() { return {}; }
};

namespace dustagg::kernels {

// The rows [group][channel] that several groups sum into.
template <class Space>
using GroupRows = Kokkos::View<double**, Kokkos::LayoutRight, typename Space::memory_space>;

// Where a pass adds each item's channels: the value of a reduction (one group), or the rows of the
// particle's group in a scatter view (several; Kokkos gives each host thread its own copy, which keeps
// the sums deterministic, and adds with atomics on GPUs, where the members' rows are far apart).
template <class Space>
class EnergySum {
 public:
  using Scatter = Kokkos::Experimental::ScatterView<double**, Kokkos::LayoutRight, Space>;
  using Access = decltype(std::declval<const Scatter&>().access());

  KOKKOS_INLINE_FUNCTION explicit EnergySum(EnergyChannels& one) : one_(&one) {}
  KOKKOS_INLINE_FUNCTION EnergySum(const Access& rows, const int* group) : rows_(&rows), group_(group) {}

  // Adds e to the sum of the group of the particle stored at `particle`.
  KOKKOS_INLINE_FUNCTION void add(int particle, const EnergyChannels& e) const {
    if (one_) {
      *one_ += e;
      return;
    }
    const Access& rows = *rows_;
    const int g = group_[particle];
    EnergyChannels::for_each(e, [&](int k, double value) {
      if (value != 0.0) rows(g, k) += value;  // most channels of most items are zero: no atomic for them
    });
  }

 private:
  EnergyChannels* one_ = nullptr;
  const Access* rows_ = nullptr;
  const int* group_ = nullptr;
};

// The ledgers in the memory of Space, and the sums of the last pass.
template <class Space>
class DeviceLedger {
 public:
  using Reducer = Kokkos::Sum<EnergyChannels, typename Space::memory_space>;

  explicit DeviceLedger(int groups = 1)
      : groups_(groups), booked_("energy_ledgers", groups), one_sum_("energy_sums"),
        group_sums_("energy_group_sums", groups > 1 ? groups : 0, EnergyChannels::count) {
    if (groups > 1) scatter_ = typename EnergySum<Space>::Scatter(group_sums_);
  }

  int groups() const { return groups_; }

  // The sums over items [begin, end) of what item(i, sum) adds with sum.add(particle, channels), each
  // into the sum of its particle's group (group: the particles' groups in storage order); they replace
  // the last pass's sums.
  template <class Item>
  void sum(const char* name, int begin, int end, const ViewOf<Space, int*>& group, const Item& item) const {
    const Kokkos::RangePolicy<Space> items(begin, end);
    if (groups_ == 1) {
      Kokkos::parallel_reduce(
          name, items, KOKKOS_LAMBDA(const int i, EnergyChannels& s) { item(i, EnergySum<Space>(s)); }, Reducer(one_sum_));
      return;
    }
    GroupRows<Space> rows = group_sums_;  // (contribute takes a non-const view)
    Kokkos::parallel_for(
        "dustagg::clear_group_sums", Kokkos::RangePolicy<Space>(0, groups_), KOKKOS_LAMBDA(const int g) {
          for (int k = 0; k < EnergyChannels::count; ++k) rows(g, k) = 0.0;
        });
    typename EnergySum<Space>::Scatter scatter = scatter_;
    scatter.reset();
    const int* group_of = group.data();
    Kokkos::parallel_for(
        name, items, KOKKOS_LAMBDA(const int i) {
          const auto access = scatter.access();
          item(i, EnergySum<Space>(access, group_of));
        });
    Kokkos::Experimental::contribute(rows, scatter);
  }

  // Adds the last sums to the ledgers; an evaluation of every contact (or wall) first replaces the
  // elastic channels, which describe its state.
  void book(bool replaces_elastic) const {
    const auto booked = booked_;
    const auto one = one_sum_;
    const GroupRows<Space> rows = group_sums_;
    const bool single = groups_ == 1;
    Kokkos::parallel_for(
        "dustagg::book_energies", Kokkos::RangePolicy<Space>(0, groups_), KOKKOS_LAMBDA(const int g) {
          EnergyChannels& e = booked(g);
          if (replaces_elastic) e.elastic_normal_J = e.elastic_rolling_J = e.elastic_sliding_J = e.elastic_twisting_J = 0.0;
          if (single) {
            e += one();
          } else {
            EnergyChannels::for_each(e, [&](int k, double& channel) { channel += rows(g, k); });
          }
        });
  }

  // The last sums, per group; a copy from the device.
  std::vector<EnergyLedger> read_sums() const {
    std::vector<EnergyLedger> out(groups_);
    if (groups_ == 1) {
      auto host = host_copy(one_sum_);
      add_channels(out[0], host());
    } else {
      auto host = host_copy(group_sums_);
      for (int g = 0; g < groups_; ++g) {
        EnergyChannels e;
        EnergyChannels::for_each(e, [&](int k, double& channel) { channel = host(g, k); });
        add_channels(out[g], e);
      }
    }
    return out;
  }

  // The ledgers' channels, per group; a copy from the device.
  std::vector<EnergyLedger> read() const {
    auto host = host_copy(booked_);
    std::vector<EnergyLedger> out(groups_);
    for (int g = 0; g < groups_; ++g) add_channels(out[g], host(g));
    return out;
  }

  // Sets the ledgers (one per group).
  void write(const std::vector<EnergyLedger>& ledgers) const {
    auto host = host_buffer(booked_);
    for (int g = 0; g < groups_; ++g) host(g) = EnergyChannels(), add_channels(host(g), ledgers.at(g));
    Kokkos::deep_copy(booked_, host);
  }

 private:
  int groups_;
  ViewOf<Space, EnergyChannels*> booked_;
  ViewOf<Space, EnergyChannels> one_sum_;  // one group: the reduction's value
  GroupRows<Space> group_sums_;             // several: [group][channel]
  typename EnergySum<Space>::Scatter scatter_;
};

}  // namespace dustagg::kernels
