// `dustagg info`: version, build, backends, and the derived constants of a material.
#include <fmt/format.h>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "kokkos/kokkos_info.hpp"
#include "physics/characteristic.hpp"
#include "python_tool.hpp"
#include "version.hpp"

namespace dustagg::app {
namespace {

struct InfoOptions {
  std::string material_file;
  bool json = false;
};

nlohmann::json material_constants(const Material& mat) {
  const ContactLaw law = sphere_sphere_law(mat);
  const ContactLaw wall = sphere_wall_law(mat);
  const Monomer mono = make_monomer(mat);
  const CharacteristicScales s = characteristic_scales(mat);
  return {{"name", mat.name},
          {"mass_kg", mono.mass_kg},
          {"moment_of_inertia_kg_m2", mono.inertia_kg_m2},
          {"effective_modulus_Pa", effective_modulus_Pa(mat)},
          {"effective_shear_modulus_Pa", effective_shear_modulus_Pa(mat)},
          {"equilibrium_contact_radius_m", law.a0_m},
          {"equilibrium_compression_m", law.delta0_m},
          {"equilibrium_distance_m", s.equilibrium_distance_m},
          {"critical_extension_m", law.delta_c_m},
          {"pull_off_force_N", law.pull_off_force_N},
          {"breaking_energy_J", s.breaking_energy_J},
          {"rolling_energy_J", s.rolling_energy_J},
          {"k_roll_N_m", law.k_roll_N_m},
          {"k_slide_N_m", law.k_slide_N_m},
          {"k_twist_Nm_rad", law.k_twist_Nm_rad},
          {"critical_rolling_torque_Nm", s.rolling_torque_crit_Nm},
          {"critical_sliding_force_N", s.sliding_force_crit_N},
          {"critical_twisting_torque_Nm", s.twisting_torque_crit_Nm},
          {"viscoelastic_constant_kg_m_s", law.viscoelastic_C_kg_m_s},
          {"normal_period_s", s.normal_period_s},
          {"sliding_period_s", s.sliding_period_s},
          {"dt_default_s", s.dt_default_s},
          {"dt_max_s", s.dt_max_s},
          {"sticking_velocity_estimate_m_s", s.sticking_velocity_estimate_m_s},
          {"wall_equilibrium_contact_radius_m", wall.a0_m},
          {"wall_pull_off_force_N", wall.pull_off_force_N}};
}

// The interpreter `dustagg plot` would use, or why there is none.
nlohmann::json python_info() {
  const PythonSearch search = find_python();
  if (!search.found) return {{"interpreter", nullptr}, {"problem", search.problem()}};
  return {{"interpreter", search.found->executable}, {"chosen_by", search.found->chosen_by}, {"package", search.package_dir}};
}

void run_info(const InfoOptions& o) {
  const KokkosBuildInfo kokkos = kokkos_build_info();
  const nlohmann::json j{{"version", version_string},
                         {"build_type", build_type},
                         {"compiler", compiler},
                         {"cpu_target", cpu_target},
                         {"precision", "double"},
                         {"units", "SI"},
                         {"kokkos_version", kokkos.version},
                         {"kokkos_spaces", kokkos.spaces},
                         {"backends", available_backends()},
                         {"python", python_info()},
                         {"material", material_constants(material_from_option(o.material_file))}};
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return;
  }
  fmt::print("dustagg {} ({} build, {}, host code for {})\n", version_string, build_type, compiler, cpu_target);
  fmt::print("Kokkos {} with execution spaces: {}\n", kokkos.version, fmt::join(kokkos.spaces, ", "));
  fmt::print("backends: {}\n", fmt::join(available_backends(), ", "));
  fmt::print("units: SI; precision: double\n");
  const nlohmann::json& python = j["python"];
  if (python["interpreter"].is_null()) fmt::print("python for figures: none ({})\n", python["problem"].get<std::string>());
  else
    fmt::print("python for figures: {} (by {}; dustagg package from {})\n", python["interpreter"].get<std::string>(),
               python["chosen_by"].get<std::string>(), python["package"].get<std::string>());
  fmt::print("material '{}':\n", j["material"]["name"].get<std::string>());
  for (const auto& [key, value] : j["material"].items())
    if (value.is_number()) fmt::print("  {:<36}{:.6g}\n", key, value.get<double>());
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand("info", "Version, build options, backends and material constants");
  cmd->add_option("--material", options->material_file, "Material file (TOML with units); default: silicate");
  cmd->add_flag("--json", options->json, "Print as JSON");
  cmd->callback([options] { run_info(*options); });
}

}  // namespace dustagg::app
