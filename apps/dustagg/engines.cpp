#include <algorithm>
#include <fmt/format.h>
#include <stdexcept>

#include "commands.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "material/material_file.hpp"
#include "reference/reference_engine.hpp"

namespace dustagg::app {

std::vector<std::string> available_backends() {
  std::vector<std::string> names{"reference"};
  for (const std::string& name : kokkos_backends()) names.push_back(name);
  return names;
}

EngineFactory engine_factory(const std::string& backend) {
  if (backend == "reference")
    return [](const EngineConfig& config, Particles particles) -> std::unique_ptr<Engine> {
      return std::make_unique<reference::ReferenceEngine>(config, std::move(particles));
    };
  const auto kokkos = kokkos_backends();
  if (std::find(kokkos.begin(), kokkos.end(), backend) != kokkos.end())
    return [backend](const EngineConfig& config, Particles particles) { return make_kokkos_engine(backend, config, particles); };
  throw std::invalid_argument(fmt::format("unknown backend '{}' (available: {})", backend,
                                          fmt::join(available_backends(), ", ")));
}

Material material_from_option(const std::string& path_or_empty) {
  return path_or_empty.empty() ? silicate() : load_material_file(path_or_empty);
}

}  // namespace dustagg::app
