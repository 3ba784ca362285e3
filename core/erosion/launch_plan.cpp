#include "erosion/launch_plan.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <tuple>

#include "io/atomic_output.hpp"

namespace dustagg {

namespace fs = std::filesystem;

LaunchPlan plan_launches(const std::vector<SweepRun>& runs, int members_per_launch) {
  if (members_per_launch < 1) throw std::invalid_argument("members_per_launch must be at least 1");
  std::vector<SweepRun> ordered = runs;
  std::stable_sort(ordered.begin(), ordered.end(), [](const SweepRun& a, const SweepRun& b) {
    return std::tie(a.target, a.variant, a.seed) < std::tie(b.target, b.variant, b.seed);
  });
  LaunchPlan plan;
  plan.members_per_launch = members_per_launch;
  for (std::size_t k = 0; k < ordered.size(); ++k) {
    if (k % static_cast<std::size_t>(members_per_launch) == 0) plan.launches.emplace_back();
    plan.launches.back().push_back(ordered[k].id);
  }
  return plan;
}

void write_launch_plan(const fs::path& path, const LaunchPlan& plan) {
  nlohmann::json launches = nlohmann::json::array();
  for (const auto& ids : plan.launches) launches.push_back(ids);
  write_text_file(path, nlohmann::json{{"members_per_launch", plan.members_per_launch}, {"launches", launches}}.dump(1) + "\n");
}

LaunchPlan read_launch_plan(const fs::path& path, const std::vector<SweepRun>& runs) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot read the launch plan '{}'", path.string()));
  LaunchPlan plan;
  std::map<std::string, int> seen;
  for (const SweepRun& run : runs) seen[run.id] = 0;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    plan.members_per_launch = j.at("members_per_launch").get<int>();
    plan.launches = j.at("launches").get<std::vector<std::vector<std::string>>>();
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(fmt::format("launch plan '{}' is corrupt: {}", path.string(), e.what()));
  }
  for (const auto& ids : plan.launches)
    for (const std::string& id : ids) {
      const auto it = seen.find(id);
      if (it == seen.end() || it->second++ > 0)
        throw std::runtime_error(fmt::format("launch plan '{}' does not match its sweep: run '{}' is {}", path.string(), id,
                                             it == seen.end() ? "not a run of the sweep" : "planned twice"));
    }
  for (const auto& [id, count] : seen)
    if (count == 0) throw std::runtime_error(fmt::format("launch plan '{}' does not match its sweep: run '{}' is missing", path.string(), id));
  return plan;
}

std::vector<SweepRun> launch_runs(const LaunchPlan& plan, int launch, const std::vector<SweepRun>& runs) {
  if (launch < 0 || static_cast<std::size_t>(launch) >= plan.launches.size())
    throw std::invalid_argument(fmt::format("--task {} is not a launch of this sweep (launches 0 to {})", launch, plan.launches.size() - 1));
  std::vector<SweepRun> out;
  for (const std::string& id : plan.launches[launch])
    for (const SweepRun& run : runs)
      if (run.id == id) out.push_back(run);
  return out;
}

}  // namespace dustagg
