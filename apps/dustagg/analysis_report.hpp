// Reports shared by the commands: a sample's structure (generate, analyze) and energies by channel
// (pair, run).
#pragma once

#include <nlohmann/json.hpp>

#include "analysis/structure.hpp"
#include "state/energy.hpp"

namespace dustagg::app {

nlohmann::json structure_report(const Sample& sample, const StructureAnalysis& a);
void print_structure(const nlohmann::json& report);

// Every channel of the ledger by name, plus "total".
nlohmann::json energy_report(const EnergyLedger& energy);

}  // namespace dustagg::app
