#include "material/material_file.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <fmt/format.h>
#include <toml++/toml.h>

namespace dustagg {
namespace {

// Units accepted for each kind of quantity, with their factor to SI.
using UnitTable = std::map<std::string, double>;
const UnitTable length_units{{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}, {"nm", 1e-9}};
const UnitTable density_units{{"kg/m3", 1.0}, {"g/cm3", 1e3}};
const UnitTable surface_energy_units{{"J/m2", 1.0}, {"mJ/m2", 1e-3}, {"erg/cm2", 1e-3}};
const UnitTable pressure_units{{"Pa", 1.0}, {"GPa", 1e9}, {"Ba", 0.1}, {"dyn/cm2", 0.1}};
const UnitTable time_units{{"s", 1.0}, {"ns", 1e-9}, {"ps", 1e-12}};
const UnitTable damping_units{{"kg/s", 1.0}, {"g/s", 1e-3}};
const UnitTable dimensionless{};

struct Field {
  const char* key;
  const UnitTable* units;  // dimensionless fields are plain numbers
  double Material::*member;
};

const Field fields[] = {
    {"radius", &length_units, &Material::radius_m},
    {"density", &density_units, &Material::density_kg_m3},
    {"surface_energy", &surface_energy_units, &Material::surface_energy_J_m2},
    {"youngs_modulus", &pressure_units, &Material::youngs_modulus_Pa},
    {"poisson_ratio", &dimensionless, &Material::poisson_ratio},
    {"critical_rolling_displacement", &length_units, &Material::critical_rolling_displacement_m},
    {"viscoelastic_time", &time_units, &Material::viscoelastic_time_s},
    {"constant_damping", &damping_units, &Material::constant_damping_kg_s},
    {"rolling_modifier", &dimensionless, &Material::rolling_modifier},
    {"sliding_modifier", &dimensionless, &Material::sliding_modifier},
    {"twisting_modifier", &dimensionless, &Material::twisting_modifier},
};

std::string unit_list(const UnitTable& units) {
  std::string out;
  for (const auto& [name, factor] : units) out += (out.empty() ? "" : ", ") + name;
  return out;
}

double parse_quantity(const toml::node& node, const Field& field) {
  if (field.units->empty()) {
    if (auto value = node.value<double>()) return *value;
    throw std::runtime_error(fmt::format("field '{}' must be a plain number", field.key));
  }
  const auto text = node.value<std::string>();
  if (!text)
    throw std::runtime_error(
        fmt::format("field '{}' must be a string \"<number> <unit>\" with unit one of: {}", field.key,
                    unit_list(*field.units)));
  std::istringstream in(*text);
  double number = 0.0;
  std::string unit, rest;
  if (!(in >> number >> unit) || (in >> rest))
    throw std::runtime_error(fmt::format("field '{}' = \"{}\" is not \"<number> <unit>\"", field.key, *text));
  const auto found = field.units->find(unit);
  if (found == field.units->end())
    throw std::runtime_error(fmt::format("field '{}' has unknown unit '{}' (allowed: {})", field.key, unit,
                                         unit_list(*field.units)));
  return number * found->second;
}

}  // namespace

Material load_material_file(const std::string& path) {
  toml::table table;
  try {
    table = toml::parse_file(path);
  } catch (const toml::parse_error& err) {
    throw std::runtime_error(fmt::format("material file '{}': {}", path, std::string(err.description())));
  }
  Material mat = silicate();
  mat.name = table["name"].value_or(std::string("unnamed"));
  try {
    for (const Field& field : fields) {
      const toml::node* node = table.get(field.key);
      if (!node) throw std::runtime_error(fmt::format("missing field '{}'", field.key));
      mat.*field.member = parse_quantity(*node, field);
    }
    if (const toml::node* node = table.get("twisting_stiffness")) {
      const std::string choice = node->value_or(std::string());
      if (choice == "reduced_shear") mat.twisting_stiffness = TwistingStiffness::reduced_shear;
      else if (choice == "half_shear") mat.twisting_stiffness = TwistingStiffness::half_shear;
      else
        throw std::runtime_error(fmt::format(
            "field 'twisting_stiffness' = '{}' (allowed: reduced_shear, half_shear)", choice));
    }
    for (const auto& [key, value] : table) {
      bool known = key == "name" || key == "twisting_stiffness";
      for (const Field& field : fields) known = known || key == field.key;
      if (!known) throw std::runtime_error(fmt::format("unknown field '{}'", std::string(key.str())));
    }
    validate_material(mat);
  } catch (const std::exception& err) {
    throw std::runtime_error(fmt::format("material file '{}': {}", path, err.what()));
  }
  return mat;
}

void validate_material(const Material& mat) {
  for (const Field& field : fields) {
    const double value = mat.*field.member;
    const bool may_be_zero = field.member == &Material::constant_damping_kg_s ||
                             field.member == &Material::viscoelastic_time_s;
    if (!std::isfinite(value) || value < 0.0 || (value == 0.0 && !may_be_zero) ||
        (field.member == &Material::poisson_ratio && !(value < 0.5)))
      throw std::invalid_argument(fmt::format("field '{}' = {} is outside its physical range", field.key, value));
  }
}

}  // namespace dustagg
