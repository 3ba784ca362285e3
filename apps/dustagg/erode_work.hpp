// A sweep's output directory while its runs are being done, by this process or by several (local
// workers, Slurm array tasks): the staging directory (.NAME.partial) with the sweep, its backend and
// its frozen launch plan; one launch run under its claim; and the collection of every run's result into
// the tables and fits, after which the directory appears under its name.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "erosion/launch_plan.hpp"
#include "erosion/launch_records.hpp"
#include "erosion/results.hpp"
#include "erosion/sweep.hpp"
#include "io/atomic_output.hpp"

namespace dustagg::app {

struct SweepWork {
  StagedDirectory dir;
  Sweep sweep;
  std::string backend;
  std::vector<SweepRun> runs;
  LaunchPlan plan;

  const std::filesystem::path& path() const { return dir.staging(); }
  std::vector<LaunchStatus> statuses() const { return launch_statuses(path(), plan); }
  LaunchStatus status(int launch) const { return launch_status(path(), plan, launch); }
};

// A new sweep directory from a sweep file: the sweep copied with its provenance and its launches planned.
struct NewSweep {
  std::string sweep_file, output, backend;
  bool overwrite = false;
  int members_per_launch = 0;  // 0: the sweep's run.members_per_launch
};
SweepWork create_sweep_work(const NewSweep& request);
// An interrupted sweep's directory (target: the name it gets when complete), alone or shared with its
// workers (a worker, or the process that submits them); a worker reads only its own target files.
enum class Access { alone, shared, worker };
SweepWork open_sweep_work(const std::filesystem::path& target, Access access);

// Plans an interrupted sweep's launches anew, members_per_launch runs each (results do not depend on
// it: a launch too large for its device's memory is run again smaller). The records of the old plan's
// launches (claims, reports, failures, logs) are removed first, so that none is read as one of the new
// plan's; finished runs are kept. `work` must hold its directory alone.
void replan_launches(SweepWork& work, int members_per_launch);

// The output directory a sweep file gets: --output, else <sweep name>-erosion.
std::string default_output(const std::string& output, const Sweep& sweep);

// Builds each target once (its first seed), as its runs will, so that what only the sample can tell (a
// cut that leaves too little) is found before any run: the name and size of each.
std::vector<std::pair<std::string, std::size_t>> build_targets(const Sweep& sweep, const std::vector<SweepRun>& runs);

enum class LaunchOutcome { ran, already_done, busy };
// Runs the unfinished runs of launch I in this process, under its claim (busy: another process holds
// it). A run counts as finished only once its result file is written; a failure is recorded for
// `--status` and rethrown. `report` receives every line of progress.
LaunchOutcome run_launch(const SweepWork& work, int launch, const std::function<void(const std::string&)>& report);

// The rows of finished runs (run_result_file), in the order given.
std::vector<ResultRow> result_rows_of(const std::filesystem::path& dir, const std::vector<SweepRun>& runs);
// results.csv, results.h5, fits.json and fits.csv of `rows` in `dir`.
void write_sweep_tables(const std::filesystem::path& dir, const std::vector<ResultRow>& rows, bool fit_unresolved);

// The tables and fits from every run's result file, then the directory committed under its name.
// Throws, naming the runs left, when some have not finished.
void collect_sweep(SweepWork& work);

}  // namespace dustagg::app
