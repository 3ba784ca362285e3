// `dustagg erode SWEEP.toml [--output DIR]`: every run of an erosion sweep, one result file per finished
// run (so `--resume DIR` redoes nothing that finished), then the results table (CSV, HDF5) and the fits.
// The runs are done in this process, by local worker processes (--jobs N) or by a Slurm job array
// (--slurm); every way shares the directory's frozen launch plan and gives the same table. The
// directory appears under its name only when the sweep is complete.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <regex>

#include "commands.hpp"
#include "erode_interim.hpp"
#include "erode_slurm.hpp"
#include "erode_status.hpp"
#include "erode_work.hpp"
#include "erode_workers.hpp"
#include "erosion/experiment.hpp"
#include "option_checks.hpp"

namespace dustagg::app {
namespace {

namespace fs = std::filesystem;

struct ErodeOptions {
  std::string sweep, backend, output, resume, status, collect, interim, jobs = "1";
  bool overwrite = false, dry_run = false, slurm = false;
  int stop_after_runs = 0;
  int members_per_launch = 0;  // 0: the sweep's run.members_per_launch
  int task = -1;
  double progress_every_s = 0.0;  // 0: 10 s on a terminal, 60 s otherwise
  SlurmOptions slurm_options;
};

// --jobs N or auto (the cores of this process's affinity mask).
int job_count(const std::string& jobs) {
  if (jobs == "auto") return usable_cores();
  std::size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(jobs, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != jobs.size() || n < 1) throw std::invalid_argument(fmt::format("--jobs {}: give a whole number of at least 1, or auto", jobs));
  return n;
}

void print_dry_run(const Sweep& sweep, const std::string& backend) {
  const std::vector<SweepRun> runs = sweep_runs(sweep);
  fmt::print("{}: {} runs ({} barrage{} each), protocol {}\n", sweep.name, runs.size(), sweep.barrages, sweep.barrages == 1 ? "" : "s",
             protocol_name(sweep.protocol));
  for (const auto& [name, size] : build_targets(sweep, runs)) fmt::print("  target {}: {} monomers\n", name, size);
  const std::vector<RunCost> costs = estimate_run_costs(sweep, runs, engine_factory(backend), 50);
  double total_s = 0.0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    fmt::print("  {}: at most {} steps, at most {:.3g} s\n", runs[k].id, costs[k].max_steps, costs[k].seconds());
    total_s += costs[k].seconds();
  }
  const bool device = backend == "kokkos-cuda" || backend == "kokkos-hip";
  fmt::print("at most {:.3g} {}-hours on {} (each run at its maximum duration; measured on this machine over 50 steps per target)\n",
             total_s / 3600.0, device ? "GPU" : "core", backend);
}

// Array task I (or a local worker): launch I of the directory, under its claim.
void run_task(const ErodeOptions& o) {
  if (o.output.empty()) throw std::invalid_argument("--task I needs --output DIR, the sweep's directory");
  const SweepWork work = open_sweep_work(o.output, Access::worker);
  const LaunchOutcome outcome = run_launch(work, o.task, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
  if (outcome == LaunchOutcome::busy) {
    const LaunchStatus s = work.status(o.task);
    throw std::runtime_error(fmt::format("launch {} of '{}' is being run by another process{}", o.task, o.output,
                                         s.record ? " (" + s.record->worker.describe() + ")" : ""));
  }
  if (outcome == LaunchOutcome::already_done) std::fprintf(stderr, "dustagg erode: launch %d had finished already\n", o.task);
}

void collect(const std::string& target) {
  if (!fs::exists(resumable_staging(target)) && fs::exists(fs::path(target) / "results.csv")) {
    fmt::print("{}: complete already; nothing to collect\n", target);  // a collect job run twice
    return;
  }
  SweepWork work = open_sweep_work(target, Access::alone);
  collect_sweep(work);
}

// The directory to work in: a new one, or the interrupted one (--resume; with --slurm also the output
// of the same sweep file, so that submitting again continues it).
SweepWork sweep_work(const ErodeOptions& o) {
  const bool resuming = !o.resume.empty();
  if (resuming && (!o.sweep.empty() || !o.output.empty() || !o.backend.empty()))
    throw std::invalid_argument("--resume DIR takes no sweep file, --backend or --output: they come from DIR");
  if (!resuming && o.sweep.empty()) throw std::invalid_argument("give a sweep file, or --resume DIR");
  // Submitting shares the directory with the tasks of an earlier submission (refused by their job ids).
  const Access access = o.slurm ? Access::shared : Access::alone;
  if (resuming) return open_sweep_work(o.resume, access);
  if (o.slurm && !o.overwrite) {
    const fs::path target = default_output(o.output, load_sweep(o.sweep));
    const fs::path staging = resumable_staging(target);
    if (fs::exists(staging / "sweep.toml") && file_text(staging / "sweep.toml") == file_text(o.sweep)) return open_sweep_work(target, access);
  }
  return create_sweep_work({o.sweep, o.output, o.backend, o.overwrite, o.members_per_launch});
}

// --resume DIR --members-per-launch K: the sweep's launches planned anew with K members, while no other
// process works in DIR (its lock, taken alone here) and no Slurm job of it waits (whose array tasks
// would run launches of the old plan by their numbers).
void replan_if_asked(const std::string& dir, int members_per_launch) {
  SweepWork work = open_sweep_work(dir, Access::alone);
  if (work.plan.members_per_launch == members_per_launch) return;
  const std::vector<std::string> active = active_slurm_jobs(work.path());
  if (!active.empty())
    throw std::runtime_error(fmt::format("--members-per-launch {}: Slurm job(s) {} of this sweep still wait or run its launches as planned "
                                         "({} members each); cancel them (scancel) first", members_per_launch,
                                         fmt::join(active, ", "), work.plan.members_per_launch));
  const int before = work.plan.members_per_launch;
  replan_launches(work, members_per_launch);
  std::fprintf(stderr, "dustagg erode: launches planned anew, up to %d runs each (were %d); finished runs are kept\n",
               members_per_launch, before);
}

// The launches not yet done, one after another in this process.
void run_here(SweepWork& work, int stop_after_runs) {
  std::size_t runs_now = 0;
  for (const LaunchStatus& s : work.statuses()) {
    if (s.state == LaunchState::done) continue;
    if (stop_after_runs > 0 && runs_now >= static_cast<std::size_t>(stop_after_runs)) {
      std::fprintf(stderr, "dustagg erode: stopped after %zu runs as asked; continue with --resume %s\n", runs_now,
                   work.dir.target().string().c_str());
      std::exit(3);
    }
    const LaunchOutcome outcome = run_launch(work, s.launch, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
    if (outcome == LaunchOutcome::busy)
      throw std::runtime_error(fmt::format("launch {} of '{}' is being run by another process; see dustagg erode --status {}", s.launch,
                                           work.dir.target().string(), work.dir.target().string()));
    work.dir.mark_resumable();
    runs_now += s.runs_left.size();
  }
}

void run_with_workers(SweepWork& work, int jobs, double progress_every_s) {
  work.dir.mark_resumable();  // the workers join it as an interrupted sweep
  work.dir.share();
  const PoolOutcome outcome = run_worker_pool(work, jobs, progress_every_s);
  if (outcome.interrupted) {
    std::fprintf(stderr, "dustagg erode: interrupted; every worker stopped; continue with --resume %s\n", work.dir.target().string().c_str());
    std::exit(130);
  }
  work.dir.take_back();
  if (outcome.not_finished > 0)
    throw std::runtime_error(fmt::format("{} launch(es) did not finish (see dustagg erode --status {}); the others are kept: continue with "
                                         "--resume {}", outcome.not_finished, work.dir.target().string(), work.dir.target().string()));
}

void erode(const ErodeOptions& o) {
  if (!o.status.empty()) return print_sweep_status(o.status);
  if (o.task >= 0) return run_task(o);
  if (!o.collect.empty()) return collect(o.collect);
  if (!o.interim.empty()) {
    fs::path dir = fs::path(o.interim).lexically_normal();
    if (!dir.has_filename()) dir = dir.parent_path();  // DIR/ names DIR
    return write_interim_tables(dir, o.output.empty() ? dir.string() + "-interim" : o.output, o.overwrite);
  }
  const int jobs = job_count(o.jobs);
  if (o.slurm && jobs > 1) throw std::invalid_argument("--jobs is for this machine, --slurm for a cluster: give one of them");
  if (o.slurm && !on_path("sbatch")) throw std::runtime_error("--slurm needs Slurm's sbatch, which is not on PATH");
  if (o.stop_after_runs > 0 && (jobs > 1 || o.slurm))
    throw std::invalid_argument("--stop-after-runs stops the runs of this one process: give it without --jobs or --slurm");
  if (o.dry_run) {
    if (o.sweep.empty()) throw std::invalid_argument("--dry-run checks a sweep file: give one");
    const Sweep sweep = load_sweep(o.sweep);
    const std::vector<std::string> available = available_backends();
    return print_dry_run(sweep, !o.backend.empty() ? o.backend : !sweep.backend.empty() ? sweep.backend : available.back());
  }
  if (!o.resume.empty() && o.members_per_launch > 0) replan_if_asked(o.resume, o.members_per_launch);
  SweepWork work = sweep_work(o);
  if (o.members_per_launch > 0 && o.members_per_launch != work.plan.members_per_launch)
    throw std::invalid_argument(fmt::format("--members-per-launch {}: this sweep's launches were planned with {} members each; plan them "
                                            "anew with dustagg erode --resume {} --members-per-launch {}", o.members_per_launch,
                                            work.plan.members_per_launch, work.dir.target().string(), o.members_per_launch));
  if (o.slurm) {
    work.dir.mark_resumable();  // the array tasks join it
    return submit_to_slurm(work, o.slurm_options);
  }
  if (jobs > 1) run_with_workers(work, jobs, o.progress_every_s);
  else run_here(work, o.stop_after_runs);
  collect_sweep(work);
}

}  // namespace

void add_erode_command(CLI::App& app) {
  auto o = std::make_shared<ErodeOptions>();
  CLI::App* cmd = app.add_subcommand("erode", "Run an erosion sweep (TOML): results table, fits, pictures");
  cmd->add_option("sweep", o->sweep, "Sweep file (see examples/erosion/)");
  cmd->add_option("--backend", o->backend, "Engine (default: the sweep's run.backend, else the fastest available)");
  cmd->add_option("--output", o->output, "Output directory to create (default: <sweep name>-erosion)");
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing output directory (or interrupted sweep)");
  cmd->add_option("--resume", o->resume, "Continue the interrupted sweep whose output directory this was");
  cmd->add_flag("--dry-run", o->dry_run, "Check the sweep file, list its runs and estimate their cost without running them");
  cmd->add_option("--members-per-launch", o->members_per_launch,
                 "Runs advanced together by one engine (default: the sweep's run.members_per_launch); results do not "
                 "change. With --resume: plan the unfinished sweep's launches anew (a launch too large for the device)")
      ->check(positive_whole_number);
  cmd->add_option("--stop-after-runs", o->stop_after_runs, "Stop after this many runs as if interrupted (for testing resume; one process, not with --jobs or --slurm)")
      ->check(positive_whole_number);
  cmd->add_option("--jobs", o->jobs, "Worker processes on this machine (auto: one per core this process may use)");
  cmd->add_option("--progress-every", o->progress_every_s, "With --jobs: seconds between progress reports (0: 10 on a terminal, 60 otherwise)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--task", o->task, "Run launch I of the sweep in --output DIR (what a Slurm array task or a worker does)")
      ->check(non_negative_whole_number);
  cmd->add_option("--status", o->status, "Show which runs of the sweep in DIR are done, running, failed or pending");
  cmd->add_option("--collect", o->collect, "Merge the finished runs of DIR into its tables and fits (the Slurm collect job)");
  cmd->add_option("--interim", o->interim,
                  "Tables and fits of the runs of the unfinished sweep DIR finished so far, into --output (default: DIR-interim)");
  cmd->add_flag("--slurm", o->slurm, "Write a Slurm job array (one task per launch) and a collect job into DIR/slurm");
  cmd->add_flag("--submit", o->slurm_options.submit, "With --slurm: submit both jobs with sbatch");
  cmd->add_option("--partition", o->slurm_options.partition, "With --slurm: the Slurm partition");
  cmd->add_option("--account", o->slurm_options.account, "With --slurm: the Slurm account");
  cmd->add_option("--time-limit", o->slurm_options.time_limit,
                 "With --slurm: each array task's limit, [D-]HH:MM:SS, or auto (twice the cost model's estimate, plus 5 min)");
  cmd->add_option("--max-parallel", o->slurm_options.max_parallel, "With --slurm: at most this many array tasks at once")
      ->check(positive_whole_number);
  cmd->add_option("--gpus-per-task", o->slurm_options.gpus_per_task, "With --slurm: GPUs of each array task")->check(positive_whole_number);
  cmd->add_option("--sbatch-arg", o->slurm_options.sbatch_args, "With --slurm: a further #SBATCH argument (repeatable)");
  cmd->callback([o, cmd] {
    if (!o->slurm)
      for (const char* name : {"--submit", "--partition", "--account", "--time-limit", "--max-parallel", "--gpus-per-task", "--sbatch-arg"})
        if (cmd->count(name) > 0) throw std::invalid_argument(fmt::format("{} is an option of --slurm", name));
    const std::string& limit = o->slurm_options.time_limit;
    if (limit != "auto" && !std::regex_match(limit, std::regex(R"((\d+-)?\d{1,2}:\d{2}:\d{2})")))
      throw std::invalid_argument(fmt::format("--time-limit {}: give [D-]HH:MM:SS or auto", limit));
    erode(*o);
  });
}

}  // namespace dustagg::app
