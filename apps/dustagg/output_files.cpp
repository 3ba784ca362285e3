#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "commands.hpp"

namespace dustagg::app {

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read '{}'", path.string()));
  return {std::istreambuf_iterator<char>(in), {}};
}

SweepOutput sweep_of_output(const std::filesystem::path& dir, bool read_targets) {
  const nlohmann::json info = nlohmann::json::parse(file_text(dir / "sweep_info.json"));
  return {load_sweep((dir / "sweep.toml").string(), info.at("base_dir").get<std::string>(), read_targets),
          info.at("backend").get<std::string>()};
}

}  // namespace dustagg::app
