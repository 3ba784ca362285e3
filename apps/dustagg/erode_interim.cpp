#include "erode_interim.hpp"

#include <chrono>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "commands.hpp"
#include "erode_work.hpp"
#include "io/atomic_output.hpp"
#include "version.hpp"

namespace dustagg::app {

namespace fs = std::filesystem;

void write_interim_tables(const fs::path& sweep_dir, const fs::path& output, bool overwrite) {
  const fs::path staging = resumable_staging(sweep_dir);
  if (!fs::exists(staging / "sweep_info.json")) {
    if (fs::exists(sweep_dir / "results.csv"))
      throw std::runtime_error(fmt::format("'{}' has finished: its own tables are complete", sweep_dir.string()));
    throw std::runtime_error(fmt::format("'{}' is not an unfinished sweep of dustagg erode (no {})", sweep_dir.string(),
                                         (staging / "sweep_info.json").string()));
  }
  const SweepOutput sweep = sweep_of_output(staging, /*read_targets=*/false);
  const std::vector<SweepRun> runs = sweep_runs(sweep.sweep);
  std::vector<SweepRun> finished;
  for (const SweepRun& run : runs)
    if (fs::exists(run_result_file(staging, run.id))) finished.push_back(run);
  if (finished.empty()) throw std::runtime_error(fmt::format("no run of '{}' has finished yet", sweep_dir.string()));

  StagedDirectory out(output, overwrite);
  write_sweep_tables(out.staging(), result_rows_of(staging, finished), sweep.sweep.fit_unresolved);
  fs::copy_file(staging / "sweep.toml", out.staging() / "sweep.toml");
  const auto now_s = std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  write_text_file(out.staging() / "interim.json", nlohmann::json{{"sweep", sweep.sweep.name},
                                                                 {"sweep_directory", fs::absolute(sweep_dir).string()},
                                                                 {"runs_finished", finished.size()},
                                                                 {"runs", runs.size()},
                                                                 {"written_unix_s", now_s},
                                                                 {"backend", sweep.backend},
                                                                 {"version", version_string}}
                                                      .dump(2));
  out.commit();
  fmt::print("{}: the tables and fits of {} of its {} runs in {}\n", sweep.sweep.name, finished.size(), runs.size(), output.string());
}

}  // namespace dustagg::app
