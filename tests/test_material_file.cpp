// Material files: named fields with units, every field required, clear errors for the rest.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "material/material_file.hpp"

namespace dustagg {
namespace {

const std::string silicate_file = std::string(DUSTAGG_EXAMPLES_DIR) + "/materials/silicate.toml";

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("dustagg_test_" + name + ".toml");
  std::ofstream(path) << text;
  return path.string();
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::string error_of(const std::string& path) {
  try {
    load_material_file(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(MaterialFile, ExampleSilicateEqualsTheBuiltIn) {
  const Material file = load_material_file(silicate_file);
  const Material built_in = silicate();
  // The file states Table 1 in CGS units; conversion multiplies by exact powers of ten, so the
  // values agree to one rounding (relative 1e-15).
  EXPECT_NEAR(file.radius_m / built_in.radius_m, 1.0, 1e-15);
  EXPECT_NEAR(file.density_kg_m3 / built_in.density_kg_m3, 1.0, 1e-15);
  EXPECT_NEAR(file.surface_energy_J_m2 / built_in.surface_energy_J_m2, 1.0, 1e-15);
  EXPECT_NEAR(file.youngs_modulus_Pa / built_in.youngs_modulus_Pa, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(file.poisson_ratio, built_in.poisson_ratio);
  EXPECT_NEAR(file.critical_rolling_displacement_m / built_in.critical_rolling_displacement_m, 1.0, 1e-15);
  EXPECT_NEAR(file.viscoelastic_time_s / built_in.viscoelastic_time_s, 1.0, 1e-15);
  EXPECT_NEAR(file.constant_damping_kg_s / built_in.constant_damping_kg_s, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(file.rolling_modifier, 8.0);
  EXPECT_DOUBLE_EQ(file.sliding_modifier, 2.5);
  EXPECT_DOUBLE_EQ(file.twisting_modifier, 1.0);
  EXPECT_EQ(file.name, "silicate");
}

TEST(MaterialFile, UnitsConvert) {
  std::string text = read_file(silicate_file);
  text.replace(text.find("\"0.6 um\""), 8, "\"6e-5 cm\"");
  const Material m = load_material_file(write_temp("units", text));
  EXPECT_NEAR(m.radius_m, 0.6e-6, 1e-21);
}

TEST(MaterialFile, MissingFieldIsNamed) {
  std::string text = read_file(silicate_file);
  const auto at = text.find("poisson_ratio");
  text.erase(at, text.find('\n', at) - at);
  EXPECT_NE(error_of(write_temp("missing", text)).find("missing field 'poisson_ratio'"), std::string::npos);
}

TEST(MaterialFile, UnknownUnitUnknownFieldAndBadValuesAreNamed) {
  const std::string text = read_file(silicate_file);
  std::string bad_unit = text;
  bad_unit.replace(bad_unit.find("\"0.6 um\""), 8, "\"0.6 furlong\"");
  EXPECT_NE(error_of(write_temp("unit", bad_unit)).find("unknown unit 'furlong'"), std::string::npos);
  EXPECT_NE(error_of(write_temp("field", text + "\ncolour = \"grey\"\n")).find("unknown field 'colour'"),
            std::string::npos);
  std::string negative = text;
  negative.replace(negative.find("\"0.6 um\""), 8, "\"-0.6 um\"");
  EXPECT_NE(error_of(write_temp("negative", negative)).find("field 'radius'"), std::string::npos);
  std::string no_unit = text;
  no_unit.replace(no_unit.find("\"0.6 um\""), 8, "0.6");
  EXPECT_NE(error_of(write_temp("nounit", no_unit)).find("\"<number> <unit>\""), std::string::npos);
}

TEST(MaterialFile, UnreadableOrCorruptFileIsNamed) {
  EXPECT_NE(error_of("/nonexistent/material.toml").find("/nonexistent/material.toml"), std::string::npos);
  const std::string corrupt = write_temp("corrupt", "radius = \"0.6 um\nthis is not toml [[[");
  EXPECT_NE(error_of(corrupt).find(corrupt), std::string::npos);
}

}  // namespace
}  // namespace dustagg
