// The energy channels a pass sums (physics.md §2.3, §2.4, §3.4, §4), in the one value type EnergyLedger
// (core/state/energy.hpp), and the engine's ledgers, one per particle group (ensemble member), kept in device memory: a
// step books its sums there with tiny kernels and never waits for them; the host reads the ledgers only
// when energies are asked for.
#pragma once

#include "host_copies.hpp"
#include "views.hpp"

#include <Kokkos_ScatterView.hpp>
#include <utility>
#include <vector>

#include "state/energy.hpp"

// The ledger is the value type of the passes' reductions (added with its +=).
template <>
struct Kokkos::reduction_identity<dustagg::EnergyLedger> {
  KOKKOS_FORCEINLINE_FUNCTION static dustagg::EnergyLedger sum() { return {}; }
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

  KOKKOS_INLINE_FUNCTION explicit EnergySum(EnergyLedger& one) : one_(&one) {}
  KOKKOS_INLINE_FUNCTION EnergySum(const Access& rows, const int* group) : rows_(&rows), group_(group) {}

  // Adds e to the sum of the group of the particle stored at `particle`.
  KOKKOS_INLINE_FUNCTION void add(int particle, const EnergyLedger& e) const {
    if (one_) {
      *one_ += e;
      return;
    }
    const Access& rows = *rows_;
    const int g = group_[particle];
    int k = 0;
    EnergyLedger::for_each_channel(
        [&](const char*, double value) {
          if (value != 0.0) rows(g, k) += value;  // most channels of most items are zero: no atomic for them
          ++k;
        },
        e);
  }

 private:
  EnergyLedger* one_ = nullptr;
  const Access* rows_ = nullptr;
  const int* group_ = nullptr;
};

// The ledgers in the memory of Space, and the sums of the last pass.
template <class Space>
class DeviceLedger {
 public:
  using Reducer = Kokkos::Sum<EnergyLedger, typename Space::memory_space>;

  explicit DeviceLedger(int groups = 1)
      : groups_(groups), booked_("energy_ledgers", groups), one_sum_("energy_sums"),
        group_sums_("energy_group_sums", groups > 1 ? groups : 0, EnergyLedger::channel_count) {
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
          name, items, KOKKOS_LAMBDA(const int i, EnergyLedger& s) { item(i, EnergySum<Space>(s)); }, Reducer(one_sum_));
      return;
    }
    GroupRows<Space> rows = group_sums_;  // (contribute takes a non-const view)
    Kokkos::parallel_for(
        "dustagg::clear_group_sums", Kokkos::RangePolicy<Space>(0, groups_), KOKKOS_LAMBDA(const int g) {
          for (int k = 0; k < EnergyLedger::channel_count; ++k) rows(g, k) = 0.0;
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
          EnergyLedger& e = booked(g);
          if (replaces_elastic) e.clear_elastic();
          if (single) {
            e += one();
          } else {
            int k = 0;
            EnergyLedger::for_each_channel([&](const char*, double& channel) { channel += rows(g, k++); }, e);
          }
        });
  }

  // The last sums, per group; a copy from the device.
  std::vector<EnergyLedger> read_sums() const {
    std::vector<EnergyLedger> out(groups_);
    if (groups_ == 1) {
      out[0] = host_copy(one_sum_)();
    } else {
      auto host = host_copy(group_sums_);
      for (int g = 0; g < groups_; ++g) {
        int k = 0;
        EnergyLedger::for_each_channel([&](const char*, double& channel) { channel = host(g, k++); }, out[g]);
      }
    }
    return out;
  }

  // The ledgers' channels, per group; a copy from the device.
  std::vector<EnergyLedger> read() const {
    auto host = host_copy(booked_);
    std::vector<EnergyLedger> out(groups_);
    for (int g = 0; g < groups_; ++g) out[g] = host(g);
    return out;
  }

  // Sets the ledgers (one per group).
  void write(const std::vector<EnergyLedger>& ledgers) const {
    auto host = host_buffer(booked_);
    for (int g = 0; g < groups_; ++g) host(g) = ledgers.at(g);
    Kokkos::deep_copy(booked_, host);
  }

 private:
  int groups_;
  ViewOf<Space, EnergyLedger*> booked_;
  ViewOf<Space, EnergyLedger> one_sum_;  // one group: the reduction's value
  GroupRows<Space> group_sums_;             // several: [group][channel]
  typename EnergySum<Space>::Scatter scatter_;
};

}  // namespace dustagg::kernels
