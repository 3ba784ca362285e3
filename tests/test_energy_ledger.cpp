// EnergyLedger's one list of channels: every field once, in the reporting order, and the sums, names and
// file columns that come from it.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "state/energy.hpp"

namespace dustagg {
namespace {

// Channel k holds 2^k: any sum of distinct channels is exact and tells which channels it took.
EnergyLedger powers_of_two() {
  EnergyLedger e;
  double value = 1.0;
  EnergyLedger::for_each_channel([&](const char*, double& channel) { channel = value, value *= 2.0; }, e);
  return e;
}

TEST(EnergyLedger, TheListVisitsEveryFieldOnceUnderItsOwnName) {
  EnergyLedger e;
  std::set<const double*> fields;
  std::set<std::string> names;
  EnergyLedger::for_each_channel([&](const char* name, double& channel) { fields.insert(&channel), names.insert(name); }, e);
  // With sizeof(EnergyLedger) == channel_count doubles (static_assert), distinct addresses are all fields.
  EXPECT_EQ(fields.size(), static_cast<std::size_t>(EnergyLedger::channel_count));
  EXPECT_EQ(names.size(), static_cast<std::size_t>(EnergyLedger::channel_count));

  // The names go with their fields: kinetic(), elastic() and dissipated() name their fields directly.
  const EnergyLedger p = powers_of_two();
  double kinetic = 0.0, elastic = 0.0, dissipated = 0.0;
  for (const auto& [name, value] : p.channels()) {
    const std::string n = name;
    (n.rfind("kinetic_", 0) == 0 ? kinetic : n.rfind("elastic_", 0) == 0 ? elastic : dissipated) += value;
  }
  EXPECT_EQ(kinetic, p.kinetic());
  EXPECT_EQ(elastic, p.elastic());
  EXPECT_EQ(dissipated, p.dissipated());
  EXPECT_EQ(p.total(), 2047.0);  // 2^11 - 1: every channel once
  EXPECT_EQ(p.kinetic_translational_J, 1.0);  // the reporting order starts with the kinetic channels
  EXPECT_EQ(p.dissipated_contact_J, 1024.0);
}

TEST(EnergyLedger, AddingAddsEveryChannel) {
  EnergyLedger sum = powers_of_two();
  sum += powers_of_two();
  const EnergyLedger once = powers_of_two();
  volatile EnergyLedger joined = powers_of_two();  // the join of Kokkos 3's reductions
  const volatile EnergyLedger& other = once;
  joined += other;
  const auto a = sum.channels(), b = once.channels();
  for (int k = 0; k < EnergyLedger::channel_count; ++k) EXPECT_EQ(a[k].second, 2.0 * b[k].second) << a[k].first;
  EXPECT_EQ(joined.dissipated_contact_J, 2048.0);
  EXPECT_EQ(joined.kinetic_translational_J, 2.0);
  EXPECT_EQ(sum_of({once, once, once}).total(), 3.0 * 2047.0);
}

TEST(EnergyLedger, ClearingTheElasticChannelsKeepsTheOthers) {
  EnergyLedger e = powers_of_two();
  e.clear_elastic();
  EXPECT_EQ(e.elastic(), 0.0);
  EXPECT_EQ(e.kinetic(), 3.0);
  EXPECT_EQ(e.dissipated(), 2047.0 - 3.0 - 60.0);  // elastic: 4 + 8 + 16 + 32
}

}  // namespace
}  // namespace dustagg
