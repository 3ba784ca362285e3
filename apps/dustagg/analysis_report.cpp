#include "analysis_report.hpp"

#include <fmt/format.h>

namespace dustagg::app {

nlohmann::json structure_report(const Sample& sample, const StructureAnalysis& a) {
  const auto optional = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json profile = nlohmann::json::array();
  for (const ProfileBin& b : a.profile) profile.push_back({b.from_m, b.to_m, b.filling_factor});
  return {{"kind", sample.kind},
          {"seed", sample.seed},
          {"n_monomers", a.n_monomers},
          {"n_contacts", a.n_contacts},
          {"n_wall_contacts", a.n_wall_contacts},
          {"coordination_number", a.coordination_number},
          {"filling_factor", a.filling_factor},
          {"radius_of_gyration_m", a.radius_of_gyration_m},
          {"outer_radius_m", a.outer_radius_m},
          {"height_m", optional(a.height_m)},
          {"fractal_dimension", optional(a.fractal_dimension)},
          {"largest_component", a.largest_component},
          {"n_components", a.n_components},
          {"profile", {{"coordinate", sample.floor_y_m ? "height_m" : "radius_m"}, {"bins", profile}}}};
}

void print_structure(const nlohmann::json& j) {
  fmt::print("kind                 {} (seed {})\n", j["kind"].get<std::string>(), j["seed"].get<std::uint64_t>());
  fmt::print("monomers             {}\n", j["n_monomers"].get<std::size_t>());
  fmt::print("contacts             {} (+ {} with the wall)\n", j["n_contacts"].get<std::size_t>(),
             j["n_wall_contacts"].get<std::size_t>());
  fmt::print("coordination number  {:.4f}\n", j["coordination_number"].get<double>());
  fmt::print("filling factor       {:.4f}\n", j["filling_factor"].get<double>());
  fmt::print("radius of gyration   {:.4g} um\n", 1e6 * j["radius_of_gyration_m"].get<double>());
  fmt::print("outer radius         {:.4g} um\n", 1e6 * j["outer_radius_m"].get<double>());
  if (!j["height_m"].is_null()) fmt::print("height               {:.4g} um\n", 1e6 * j["height_m"].get<double>());
  if (!j["fractal_dimension"].is_null()) fmt::print("fractal dimension    {:.3f}\n", j["fractal_dimension"].get<double>());
  fmt::print("components           {} (largest {})\n", j["n_components"].get<std::size_t>(), j["largest_component"].get<std::size_t>());
}

nlohmann::json energy_report(const EnergyLedger& energy) {
  nlohmann::json j;
  for (const auto& [name, value] : energy.channels()) j[name] = value;
  j["total"] = energy.total();
  return j;
}

}  // namespace dustagg::app
