// Materials from TOML files with named fields and explicit units, e.g.
//   radius = "0.6 um"   density = "2.65 g/cm3"   youngs_modulus = "54 GPa"   poisson_ratio = 0.17
// Every field is required; unknown fields and unknown units are errors.
#pragma once

#include <string>

#include "physics/material.hpp"

namespace dustagg {

// Throws std::runtime_error with the file name and the offending field.
Material load_material_file(const std::string& path);

// Throws std::invalid_argument naming the first field outside its physical range.
void validate_material(const Material& mat);

}  // namespace dustagg
