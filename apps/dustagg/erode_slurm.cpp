#include "erode_slurm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include "commands.hpp"
#include "erosion/experiment.hpp"
#include "version.hpp"

namespace dustagg::app {

namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& word) {
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct CommandOutput {
  int status = 0;
  std::string text;  // stdout and stderr
};

CommandOutput run_command(const std::vector<std::string>& words) {
  std::string line;
  for (const std::string& w : words) line += (line.empty() ? "" : " ") + quoted(w);
  FILE* pipe = ::popen((line + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error(fmt::format("cannot run {}", words.front()));
  CommandOutput out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) out.text += buffer.data();
  const int status = ::pclose(pipe);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  while (!out.text.empty() && (out.text.back() == '\n' || out.text.back() == ' ')) out.text.pop_back();
  return out;
}

// "0-3,5,7-9": the launches an array's tasks are.
std::string array_spec(const std::vector<int>& launches) {
  std::string spec;
  for (std::size_t k = 0; k < launches.size();) {
    std::size_t end = k;
    while (end + 1 < launches.size() && launches[end + 1] == launches[end] + 1) ++end;
    spec += (spec.empty() ? "" : ",") + (end == k ? std::to_string(launches[k]) : fmt::format("{}-{}", launches[k], launches[end]));
    k = end + 1;
  }
  return spec;
}

fs::path jobs_file(const fs::path& sweep_dir) { return sweep_dir / "slurm" / "jobs.json"; }

nlohmann::json read_jobs(const fs::path& sweep_dir) {
  std::ifstream in(jobs_file(sweep_dir));
  if (!in) return nlohmann::json::array();
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_array() ? j : nlohmann::json::array();
}

// The #SBATCH lines every job of the sweep has: name, log, and the user's partition, account and arguments.
std::string common_header(const SweepWork& work, const SlurmOptions& o, const std::string& name, const std::string& log) {
  std::string h = fmt::format("#!/bin/bash\n#SBATCH --job-name={}\n#SBATCH --output={}\n#SBATCH --ntasks=1\n", name,
                              (work.path() / "slurm" / "logs" / log).string());
  if (!o.partition.empty()) h += fmt::format("#SBATCH --partition={}\n", o.partition);
  if (!o.account.empty()) h += fmt::format("#SBATCH --account={}\n", o.account);
  for (const std::string& arg : o.sbatch_args) h += fmt::format("#SBATCH {}\n", arg);
  return h;
}

// The limit of every array task: the longest launch left, by the cost model.
std::string array_time_limit(const SweepWork& work, const SlurmOptions& o, const std::vector<int>& launches) {
  if (o.time_limit != "auto") return o.time_limit;
  std::vector<SweepRun> runs;
  for (int l : launches)
    for (const SweepRun& run : launch_runs(work.plan, l, work.runs)) runs.push_back(run);
  const std::vector<RunCost> costs = estimate_run_costs(work.sweep, runs, engine_factory(work.backend));
  double longest_s = 0.0;
  std::size_t k = 0;
  for (int l : launches) {
    double launch_s = 0.0;
    for (std::size_t m = 0; m < work.plan.launches[l].size(); ++m) launch_s += costs[k++].seconds();
    longest_s = std::max(longest_s, launch_s);
  }
  return slurm_time(launch_time_limit_s(longest_s));
}

}  // namespace

// Twice the estimate (the driver's checks and a busier node are not in the probe) and five minutes for
// starting the process and building the target.
double launch_time_limit_s(double estimated_s) { return 2.0 * estimated_s + 300.0; }

std::string slurm_time(double seconds) {
  const long minutes = static_cast<long>(std::ceil(seconds / 60.0));
  return fmt::format("{}-{:02}:{:02}:00", minutes / 1440, minutes / 60 % 24, minutes % 60);
}

bool on_path(const std::string& command) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(start, end - start)) / command;
    if (::access(candidate.c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

std::vector<std::string> active_slurm_jobs(const fs::path& sweep_dir) {
  std::vector<std::string> active;
  if (!on_path("squeue")) return active;
  for (const nlohmann::json& submission : read_jobs(sweep_dir))
    for (const char* key : {"array_job", "collect_job"}) {
      const std::string id = submission.value(key, "");
      if (id.empty()) continue;
      // A job that has ended is unknown to squeue (an error) or listed without tasks.
      const CommandOutput q = run_command({"squeue", "--noheader", "--array", "--format=%i", "--jobs=" + id});
      if (q.status == 0 && !q.text.empty()) active.push_back(id);
    }
  return active;
}

void submit_to_slurm(SweepWork& work, const SlurmOptions& o) {
  const std::vector<std::string> active = active_slurm_jobs(work.path());
  if (!active.empty())
    throw std::runtime_error(fmt::format("tasks of '{}' are still queued or running in Slurm (jobs {}): wait for them or scancel them "
                                         "before submitting again", work.dir.target().string(), fmt::join(active, ", ")));
  std::vector<int> launches;
  for (const LaunchStatus& s : work.statuses())
    if (s.state != LaunchState::done) launches.push_back(s.launch);
  const fs::path slurm = work.path() / "slurm";
  fs::create_directories(slurm / "logs");
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const std::string target = fs::absolute(work.dir.target()).string(), name = "dustagg-" + work.sweep.name;
  const std::string rerun = fmt::format("# Written by dustagg {}. Submit what did not finish again with: dustagg erode --resume {} --slurm --submit\n",
                                        version_string, target);
  if (!launches.empty()) {
    std::string array = common_header(work, o, name, "array-%A_%a.out") + rerun;
    array += fmt::format("#SBATCH --array={}{}\n#SBATCH --time={}\n", array_spec(launches),
                         o.max_parallel > 0 ? fmt::format("%{}", o.max_parallel) : "", array_time_limit(work, o, launches));
    if (o.gpus_per_task > 0) array += fmt::format("#SBATCH --gpus-per-task={}\n", o.gpus_per_task);
    array += "# One task per launch of launches.json; OpenMP builds use the cores Slurm gives the task.\n";
    array += "export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}\n";
    array += fmt::format("exec {} erode --output {} --task \"$SLURM_ARRAY_TASK_ID\"\n", quoted(exe), quoted(target));
    write_text_file(slurm / "array.sbatch", array);
  }
  std::string collect = common_header(work, o, name + "-collect", "collect-%j.out") + rerun;
  collect += "#SBATCH --time=0-00:30:00\n";
  collect += fmt::format("{} erode --collect {} || exit $?\n", quoted(exe), quoted(target));
  collect += fmt::format("{} plot {} || echo 'dustagg: the figures were not made (see above); the results are complete'\n", quoted(exe),
                         quoted(target));
  write_text_file(slurm / "collect.sbatch", collect);
  fmt::print("{}: {} of {} launches to run; scripts in {}\n", work.sweep.name, launches.size(), work.plan.launches.size(), slurm.string());
  if (!o.submit) {
    fmt::print("submit them with: dustagg erode --resume {} --slurm --submit (or sbatch them yourself, collect.sbatch with "
               "--dependency=afterany:ARRAY_JOB)\n", target);
    return;
  }
  work.dir.release();  // the tasks, once started, work in it (mark_resumable: it is kept)
  nlohmann::json submission{{"launches", launches}};
  std::string array_job;
  if (!launches.empty()) {
    const CommandOutput a = run_command({"sbatch", "--parsable", (slurm / "array.sbatch").string()});
    if (a.status != 0) throw std::runtime_error(fmt::format("sbatch refused the array job: {}", a.text));
    array_job = a.text.substr(0, a.text.find(';'));
    submission["array_job"] = array_job;
  }
  std::vector<std::string> collect_command{"sbatch", "--parsable"};
  if (!array_job.empty()) collect_command.push_back("--dependency=afterany:" + array_job);
  collect_command.push_back((slurm / "collect.sbatch").string());
  const CommandOutput c = run_command(collect_command);
  if (c.status != 0) throw std::runtime_error(fmt::format("sbatch refused the collect job: {}", c.text));
  submission["collect_job"] = c.text.substr(0, c.text.find(';'));
  nlohmann::json jobs = read_jobs(work.path());
  jobs.push_back(submission);
  write_text_file(jobs_file(work.path()), jobs.dump(1) + "\n");
  fmt::print("submitted: array job {} ({} tasks), collect job {}\n", array_job.empty() ? "none" : array_job, launches.size(),
             submission["collect_job"].get<std::string>());
}

}  // namespace dustagg::app
