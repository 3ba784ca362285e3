// What the processes working on a sweep leave in DIR/launches/, so that any other process (a worker, a
// Slurm array task, `erode --status`, a resubmission) can tell the state of each launch without asking
// them: I.lock, locked while a process runs launch I (each launch is run by one process at a time);
// I.running.json, who runs it and how far it is; I.failed.json, why its last attempt failed. Whether a
// launch is done is told only by its runs' result files (DIR/runs/ID.json). Nothing here compares clocks
// of different machines: times are measured by the process that writes them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "erosion/erosion_run.hpp"
#include "erosion/launch_plan.hpp"

namespace dustagg {

// Who works on a launch: the host and process, and the Slurm job (JOB_TASK of an array) when under Slurm.
struct LaunchWorker {
  std::string host, slurm_job;
  long pid = 0;
  static LaunchWorker this_process();
  std::string describe() const;  // "host node3 pid 4242 (Slurm job 17_3)"
};

struct LaunchRecord {
  LaunchWorker worker;
  std::string run;                 // the runs of the launch still to finish, comma-separated
  LaunchClock clock;
  std::string error;               // failed attempts only
};

// Held while this process runs launch I: claim() returns nothing when another process holds it.
class LaunchClaim {
 public:
  static std::optional<LaunchClaim> claim(const std::filesystem::path& sweep_dir, int launch, const std::string& runs);
  LaunchClaim(LaunchClaim&& other) noexcept;
  LaunchClaim(const LaunchClaim&) = delete;
  LaunchClaim& operator=(const LaunchClaim&) = delete;
  ~LaunchClaim();  // releases the lock; the running record is left only when neither finished() nor failed() was called

  void report(const LaunchClock& clock);      // rewrites I.running.json (atomically)
  void failed(const std::string& error);      // writes I.failed.json
  void finished();

 private:
  LaunchClaim() = default;
  std::filesystem::path dir_;
  int launch_ = -1, fd_ = -1;
  LaunchRecord record_;
};

enum class LaunchState { done, running, failed, interrupted, pending };
const char* launch_state_name(LaunchState state);

struct LaunchStatus {
  int launch = 0;
  LaunchState state = LaunchState::pending;
  std::vector<std::string> runs_left;  // runs without a result file
  std::optional<LaunchRecord> record;  // running: the worker's latest report; failed: its error; interrupted: who it was
};

// "barrage 1 of 2, 1.2 of at most 3 us simulated, 3400 steps/s" (empty before the first report).
std::string describe_clock(const LaunchClock& clock);

// A run's result file under sweep_dir: it exists once the run has finished (a run counts as done by it alone).
std::filesystem::path run_result_file(const std::filesystem::path& sweep_dir, const std::string& run_id);

// Launch I of the plan, and every launch, by their files under sweep_dir.
LaunchStatus launch_status(const std::filesystem::path& sweep_dir, const LaunchPlan& plan, int launch);
std::vector<LaunchStatus> launch_statuses(const std::filesystem::path& sweep_dir, const LaunchPlan& plan);

// The lock files of a finished sweep, removed before it is committed (records stay only while useful).
void remove_launch_locks(const std::filesystem::path& sweep_dir);

}  // namespace dustagg
