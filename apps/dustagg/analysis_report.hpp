// The JSON and text reports of a sample's structure, shared by generate and analyze.
#pragma once

#include <nlohmann/json.hpp>

#include "analysis/structure.hpp"

namespace dustagg::app {

nlohmann::json structure_report(const Sample& sample, const StructureAnalysis& a);
void print_structure(const nlohmann::json& report);

}  // namespace dustagg::app
