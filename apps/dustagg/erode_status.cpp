#include "erode_status.hpp"

#include <fmt/format.h>
#include <map>

#include "commands.hpp"
#include "erode_slurm.hpp"
#include "erosion/launch_records.hpp"
#include "io/atomic_output.hpp"

namespace dustagg::app {

namespace fs = std::filesystem;

void print_sweep_status(const fs::path& target) {
  const fs::path staging = resumable_staging(target);
  const bool complete = !fs::exists(staging) && fs::exists(target / "results.csv");
  const fs::path dir = complete ? target : staging;
  if (!fs::exists(dir / "sweep_info.json"))
    throw std::runtime_error(fmt::format("'{}' is not a sweep of dustagg erode, finished or not (no {} and no {})", target.string(),
                                         (target / "results.csv").string(), (staging / "sweep_info.json").string()));
  const SweepOutput output = sweep_of_output(dir, /*read_targets=*/false);
  const std::vector<SweepRun> runs = sweep_runs(output.sweep);
  if (complete) {
    fmt::print("{} ({}): complete, {} runs on {}\n", output.sweep.name, target.string(), runs.size(), output.backend);
    return;
  }
  const LaunchPlan plan = read_launch_plan(dir / "launches.json", runs);
  const std::vector<LaunchStatus> statuses = launch_statuses(dir, plan);
  std::map<LaunchState, std::size_t> runs_in, launches_in;
  for (const LaunchStatus& s : statuses) {
    const std::size_t size = plan.launches[s.launch].size();
    runs_in[LaunchState::done] += size - s.runs_left.size();
    if (s.state != LaunchState::done) runs_in[s.state] += s.runs_left.size();
    ++launches_in[s.state];
  }
  fmt::print("{} ({}): {} of {} runs done, {} running, {} failed, {} interrupted, {} pending; {} launches on {}\n", output.sweep.name,
             target.string(), runs_in[LaunchState::done], runs.size(), runs_in[LaunchState::running], runs_in[LaunchState::failed],
             runs_in[LaunchState::interrupted], runs_in[LaunchState::pending], plan.launches.size(), output.backend);
  for (const LaunchStatus& s : statuses) {
    if (s.state == LaunchState::done) continue;
    const std::string runs_left = fmt::format("{}", fmt::join(s.runs_left, ", "));
    std::string detail;
    if (s.state == LaunchState::running && s.record) {
      const std::string clock = describe_clock(s.record->clock);
      detail = fmt::format(" on {}{}", s.record->worker.describe(), clock.empty() ? "" : ": " + clock);
    } else if (s.state == LaunchState::failed) {
      detail = fmt::format(" on {}: {}", s.record->worker.describe(), s.record->error);
    } else if (s.state == LaunchState::interrupted) {
      detail = fmt::format(" (its process, {}, stopped before finishing)", s.record->worker.describe());
    }
    fmt::print("  launch {} {}{} [{}]\n", s.launch, launch_state_name(s.state), detail, runs_left);
  }
  const std::vector<std::string> queued = active_slurm_jobs(dir);
  if (!queued.empty()) fmt::print("  Slurm jobs of this sweep still queued or running: {}\n", fmt::join(queued, ", "));
  if (launches_in[LaunchState::failed] + launches_in[LaunchState::interrupted] + launches_in[LaunchState::pending] > 0)
    fmt::print("  continue with: dustagg erode --resume {} [--jobs N | --slurm --submit]\n", target.string());
}

}  // namespace dustagg::app
