// The energy channels a pass sums (physics.md §2.3, §2.4, §3.4, §4), in the one value type EnergyLedger
// (core/state/energy.hpp), and the engine's ledgers, one per particle group (ensemble member), kept in device memory: a
// step books its sums there with tiny kernels and never waits for them; the host reads the ledgers only
// when energies are asked for.
#pragma once

#include "host_copies.hpp"
#include "views.hpp"

#include <Kokkos_ScatterView.hpp>
#include <type_traits>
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

  // add(particle(l), energies(l)) for l = 0 ... count - 1, in that order. With one sum it is read once
  // and written once: added through the pointer, it was reloaded after every store of the pass.
  template <class Particle, class Energies>
  KOKKOS_INLINE_FUNCTION void add_in_order(int count, const Particle& particle, const Energies& energies) const {
    if (one_) {
      EnergyLedger sum = *one_;
      for (int l = 0; l < count; ++l) sum += energies(l);
      *one_ = sum;
      return;
    }
    for (int l = 0; l < count; ++l) add(particle(l), energies(l));
  }

 private:
  EnergyLedger* one_ = nullptr;
  const Access* rows_ = nullptr;
  const int* group_ = nullptr;
};

// Whether a scatter view adds into copies of the rows, which contribute() then adds to the rows (host
// threads), or into the rows themselves, which its reset() clears (Serial, and GPUs with atomics).
template <class Scatter>
struct AddsIntoCopies : std::true_type {};
template <class Data, class Layout, class Device, class Op, class Contribution>
struct AddsIntoCopies<Kokkos::Experimental::ScatterView<Data, Layout, Device, Op, Kokkos::Experimental::ScatterNonDuplicated, Contribution>>
    : std::false_type {};

// The ledgers in the memory of Space, and the sums of the last passes. A pass's sums wait in a slot and
// are booked with those of later passes by one kernel when the slots are full or the ledgers are read:
// the same additions in the same order as booking each pass at once, with one kernel every few steps
// instead of one a pass (a step has two, the pair forces and the walls; a kernel that does almost nothing
// costs a fork and a join on OpenMP and a launch on a GPU). Move-only: the pending slots are host state.
template <class Space>
class DeviceLedger {
 public:
  using Reducer = Kokkos::Sum<EnergyLedger, typename Space::memory_space>;
  static constexpr int slots = 8;

  explicit DeviceLedger(int groups = 1)
      : groups_(groups), booked_("energy_ledgers", groups), one_sums_("energy_sums", slots),
        group_sums_("energy_group_sums", groups > 1 ? slots * groups : 0, EnergyLedger::channel_count) {
    if (groups > 1)
      for (int s = 0; s < slots; ++s) scatter_[s] = typename EnergySum<Space>::Scatter(slot_rows(s));
  }
  DeviceLedger(DeviceLedger&&) = default;
  DeviceLedger& operator=(DeviceLedger&&) = default;

  int groups() const { return groups_; }

  // The sums over items [begin, end) of what item(i, sum) adds with sum.add(particle, channels), each
  // into the sum of its particle's group (group: the particles' groups in storage order), into a free
  // slot; book() keeps them for the ledgers, read_sums() reads them.
  template <class Item>
  void sum(const char* name, int begin, int end, const ViewOf<Space, int*>& group, const Item& item) const {
    if (pending_ == slots) flush();
    last_slot_ = pending_;
    const Kokkos::RangePolicy<Space> items(begin, end);
    if (groups_ == 1) {
      const typename Reducer::result_view_type slot(one_sums_.data() + last_slot_);
      Kokkos::parallel_reduce(
          name, items, KOKKOS_LAMBDA(const int i, EnergyLedger& s) { item(i, EnergySum<Space>(s)); }, Reducer(slot));
      return;
    }
    GroupRows<Space> rows = slot_rows(last_slot_);  // (contribute takes a non-const view)
    using Scatter = typename EnergySum<Space>::Scatter;
    if constexpr (AddsIntoCopies<Scatter>::value) {
      Kokkos::parallel_for(
          "dustagg::clear_group_sums", Kokkos::RangePolicy<Space>(0, groups_), KOKKOS_LAMBDA(const int g) {
            for (int k = 0; k < EnergyLedger::channel_count; ++k) rows(g, k) = 0.0;
          });
    }
    Scatter scatter = scatter_[last_slot_];
    scatter.reset();
    const int* group_of = group.data();
    Kokkos::parallel_for(
        name, items, KOKKOS_LAMBDA(const int i) {
          const auto access = scatter.access();
          item(i, EnergySum<Space>(access, group_of));
        });
    Kokkos::Experimental::contribute(rows, scatter);
  }

  // Keeps the last sums for the ledgers; an evaluation of every contact (or wall) first replaces the
  // elastic channels, which describe its state.
  void book(bool replaces_elastic) const {
    replaces_elastic_ |= static_cast<unsigned>(replaces_elastic) << pending_;
    ++pending_;
  }

  // Adds the kept sums to the ledgers, slot by slot in the order they were kept. (Public: nvcc refuses
  // a device lambda in a private member function.)
  void flush() const {
    if (pending_ == 0) return;
    const auto booked = booked_;
    const auto sums = one_sums_;
    const GroupRows<Space> rows = group_sums_;
    const int pending = pending_, groups = groups_;
    const unsigned replaces = replaces_elastic_;
    Kokkos::parallel_for(
        "dustagg::book_energies", Kokkos::RangePolicy<Space>(0, groups_), KOKKOS_LAMBDA(const int g) {
          EnergyLedger& e = booked(g);
          for (int s = 0; s < pending; ++s) {
            if ((replaces >> s) & 1u) e.clear_elastic();
            if (groups == 1) {
              e += sums(s);
            } else {
              int k = 0;
              EnergyLedger::for_each_channel([&](const char*, double& channel) { channel += rows(s * groups + g, k++); }, e);
            }
          }
        });
    pending_ = 0, replaces_elastic_ = 0;
  }

  // The last sums, per group; a copy from the device.
  std::vector<EnergyLedger> read_sums() const {
    std::vector<EnergyLedger> out(groups_);
    if (groups_ == 1) {
      out[0] = host_copy(one_sums_)(last_slot_);
    } else {
      auto host = host_copy(slot_rows(last_slot_));
      for (int g = 0; g < groups_; ++g) {
        int k = 0;
        EnergyLedger::for_each_channel([&](const char*, double& channel) { channel = host(g, k++); }, out[g]);
      }
    }
    return out;
  }

  // The ledgers' channels, per group; a copy from the device.
  std::vector<EnergyLedger> read() const {
    flush();
    auto host = host_copy(booked_);
    std::vector<EnergyLedger> out(groups_);
    for (int g = 0; g < groups_; ++g) out[g] = host(g);
    return out;
  }

  // Sets the ledgers (one per group); sums not yet booked are dropped.
  void write(const std::vector<EnergyLedger>& ledgers) const {
    pending_ = 0, replaces_elastic_ = 0;
    auto host = host_buffer(booked_);
    for (int g = 0; g < groups_; ++g) host(g) = ledgers.at(g);
    Kokkos::deep_copy(booked_, host);
  }

 private:
  // Several groups: slot s's rows [group][channel], a block of group_sums_.
  GroupRows<Space> slot_rows(int s) const {
    return GroupRows<Space>(group_sums_.data() + static_cast<std::size_t>(s) * groups_ * EnergyLedger::channel_count, groups_,
                            EnergyLedger::channel_count);
  }

  int groups_;
  ViewOf<Space, EnergyLedger*> booked_;
  ViewOf<Space, EnergyLedger*> one_sums_;  // one group: a reduction's value per slot
  GroupRows<Space> group_sums_;            // several: [slot * groups + group][channel]
  typename EnergySum<Space>::Scatter scatter_[slots];
  // The slots [0, pending_) wait to be booked (bit s of replaces_elastic_: slot s replaces the elastic
  // channels); the last pass summed into last_slot_. Mutable: booking later changes no ledger's value
  // as read.
  mutable int pending_ = 0, last_slot_ = 0;
  mutable unsigned replaces_elastic_ = 0;
};

}  // namespace dustagg::kernels
