#include "erode_work.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "erosion/results.hpp"
#include "io/sample_io.hpp"
#include "version.hpp"

namespace dustagg::app {

namespace fs = std::filesystem;

namespace {

// The body left after the last barrage (before/after pictures, the paper's Fig. 4).
Sample body_after(const ExperimentResult& r) {
  Sample s;
  s.kind = "eroded";
  s.floor_y_m = r.after.floor_y_m;
  for (std::size_t p = 0; p < r.after.position_m.size(); ++p)
    if (r.after_in_body[p]) s.position_m.push_back(r.after.position_m[p]);
  return s;
}

// A before/after sample, replaced atomically (a run interrupted after its pictures but before its result
// file is redone on resume). A body destroyed down to nothing has no picture.
void write_picture_sample(const fs::path& path, const Sample& sample, const Material& mat) {
  if (sample.position_m.empty()) return;
  StagedFile staged(path, /*overwrite=*/true);
  write_sample(staged.staging().string(), sample, mat);
  staged.commit();
}

std::vector<SweepRun> unfinished(const SweepWork& work, const std::vector<SweepRun>& runs) {
  std::vector<SweepRun> out;
  for (const SweepRun& run : runs)
    if (!fs::exists(run_result_file(work.path(), run.id))) out.push_back(run);
  return out;
}

std::string ids_of(const std::vector<SweepRun>& runs) {
  std::string ids;
  for (const SweepRun& run : runs) ids += (ids.empty() ? "" : ", ") + run.id;
  return ids;
}

// The plan of a directory (one written before plans were frozen gets the plan its sweep implies).
LaunchPlan plan_of(const fs::path& dir, const Sweep& sweep, const std::vector<SweepRun>& runs) {
  const fs::path file = dir / "launches.json";
  if (fs::exists(file)) return read_launch_plan(file, runs);
  LaunchPlan plan = plan_launches(runs, sweep.members_per_launch);
  write_launch_plan(file, plan);
  return plan;
}

}  // namespace

std::string default_output(const std::string& output, const Sweep& sweep) {
  return output.empty() ? sweep.name + "-erosion" : output;
}

std::vector<std::pair<std::string, std::size_t>> build_targets(const Sweep& sweep, const std::vector<SweepRun>& runs) {
  std::vector<std::pair<std::string, std::size_t>> sizes;
  for (std::size_t t = 0; t < sweep.targets.size(); ++t) {
    const auto first = std::find_if(runs.begin(), runs.end(), [t](const SweepRun& r) { return r.target == static_cast<int>(t); });
    sizes.emplace_back(fmt::format("{} (seed {})", sweep.targets[t].name, first->seed),
                       sweep_target_sample(sweep, *first).position_m.size());
  }
  return sizes;
}

SweepWork create_sweep_work(const NewSweep& request) {
  Sweep sweep = load_sweep(request.sweep_file);  // every problem of the file is reported here, before any run
  std::vector<SweepRun> runs = sweep_runs(sweep);
  build_targets(sweep, runs);
  const std::vector<std::string> available = available_backends();
  const std::string backend = !request.backend.empty() ? request.backend : !sweep.backend.empty() ? sweep.backend : available.back();
  engine_factory(backend);  // refuses an unknown backend now
  std::vector<fs::path> inputs{request.sweep_file};
  for (const SweepTarget& t : sweep.targets) inputs.emplace_back(t.sample.file);
  StagedDirectory dir = StagedDirectory::resumable(default_output(request.output, sweep), request.overwrite, inputs);
  fs::copy_file(request.sweep_file, dir.staging() / "sweep.toml", fs::copy_options::overwrite_existing);
  write_text_file(dir.staging() / "sweep_info.json",
             nlohmann::json{{"source", fs::absolute(request.sweep_file).string()},
                            {"base_dir", fs::absolute(request.sweep_file).parent_path().string()},
                            {"backend", backend},
                            {"version", version_string}}
                 .dump(2));
  fs::create_directories(dir.staging() / "runs");
  fs::create_directories(dir.staging() / "launches");
  const LaunchPlan plan = plan_launches(runs, request.members_per_launch > 0 ? request.members_per_launch : sweep.members_per_launch);
  write_launch_plan(dir.staging() / "launches.json", plan);
  return SweepWork{std::move(dir), std::move(sweep), backend, std::move(runs), plan};
}

SweepWork open_sweep_work(const fs::path& target, Access access) {
  StagedDirectory dir = StagedDirectory::resume(target, /*shared=*/access != Access::alone);
  SweepOutput output = sweep_of_output(dir.staging(), /*read_targets=*/access != Access::worker);
  std::vector<SweepRun> runs = sweep_runs(output.sweep);
  LaunchPlan plan = plan_of(dir.staging(), output.sweep, runs);
  fs::create_directories(dir.staging() / "runs");
  fs::create_directories(dir.staging() / "launches");
  return SweepWork{std::move(dir), std::move(output.sweep), output.backend, std::move(runs), std::move(plan)};
}

void replan_launches(SweepWork& work, int members_per_launch) {
  LaunchPlan plan = plan_launches(work.runs, members_per_launch);
  const fs::path records = work.path() / "launches";
  fs::remove_all(records);
  fs::create_directories(records);
  write_launch_plan(work.path() / "launches.json", plan);
  work.plan = std::move(plan);
}

LaunchOutcome run_launch(const SweepWork& work, int launch, const std::function<void(const std::string&)>& report) {
  const std::vector<SweepRun> members = launch_runs(work.plan, launch, work.runs);
  const std::vector<SweepRun> left = unfinished(work, members);
  if (left.empty()) return LaunchOutcome::already_done;
  std::optional<LaunchClaim> claim = LaunchClaim::claim(work.path(), launch, ids_of(left));
  if (!claim) return LaunchOutcome::busy;
  // Again under the claim: another process may have finished them between the two looks.
  const std::vector<SweepRun> batch = unfinished(work, members);
  if (batch.empty()) {
    claim->finished();
    return LaunchOutcome::already_done;
  }
  report(fmt::format("dustagg erode: launch {} of {} on {}: {}", launch, work.plan.launches.size(), work.backend, ids_of(batch)));
  ProgressReport progress;
  progress.line = [&report](const std::string& line) { report("  " + line); };
  auto last_record = std::chrono::steady_clock::now() - std::chrono::hours(1);
  progress.clock = [&claim, &last_record](const LaunchClock& clock) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_record < std::chrono::seconds(2)) return;  // a record a reader sees often enough, not a file per check
    last_record = now;
    claim->report(clock);
  };
  try {
    const std::vector<ExperimentResult> results = run_experiments(work.sweep, batch, engine_factory(work.backend), progress);
    for (std::size_t k = 0; k < batch.size(); ++k) {
      const SweepRun& run = batch[k];
      const fs::path runs_dir = work.path() / "runs";
      if (run.seed == work.sweep.seeds.front()) {  // pictures of the first seed of each point
        const Material& mat = work.sweep.variants[run.variant].material;
        write_picture_sample(runs_dir / (run.id + ".before.h5"), results[k].before, mat);
        write_picture_sample(runs_dir / (run.id + ".after.h5"), body_after(results[k]), mat);
      }
      // Last: a run counts as finished only with its result file.
      write_run_file(run_result_file(work.path(), run.id).string(), result_rows(work.sweep, run, results[k], work.backend));
    }
  } catch (const std::exception& e) {
    claim->failed(e.what());
    throw;
  }
  claim->finished();
  return LaunchOutcome::ran;
}

std::vector<ResultRow> result_rows_of(const fs::path& dir, const std::vector<SweepRun>& runs) {
  std::vector<ResultRow> rows;
  for (const SweepRun& run : runs)
    for (const ResultRow& row : read_run_file(run_result_file(dir, run.id).string())) rows.push_back(row);
  return rows;
}

void write_sweep_tables(const fs::path& dir, const std::vector<ResultRow>& rows, bool fit_unresolved) {
  write_results_csv((dir / "results.csv").string(), rows);
  write_results_h5((dir / "results.h5").string(), rows);
  const SweepFits fits = fit_sweep(rows, fit_unresolved);
  std::size_t left_out = 0;
  for (const EpsilonFit& f : fits.epsilon) left_out += f.left_out;
  if (left_out > 0)
    std::fprintf(stderr, "dustagg erode: warning: %zu barrage(s) left out of the fits: they ended at run.max_duration with projectiles "
                 "that never reached the target (column unresolved_projectile_monomers); lengthen the runs, or set "
                 "run.fit_unresolved = true to fit them anyway\n", left_out);
  write_fits((dir / "fits.json").string(), (dir / "fits.csv").string(), fits);
}

void collect_sweep(SweepWork& work) {
  const std::vector<SweepRun> left = unfinished(work, work.runs);
  if (!left.empty())
    throw std::runtime_error(fmt::format("{} of the {} runs of '{}' have not finished ({}{}); see dustagg erode --status {}", left.size(),
                                         work.runs.size(), work.dir.target().string(), left.front().id,
                                         left.size() > 1 ? ", ..." : "", work.dir.target().string()));
  // The table in the sweep's run order, however the runs were split across processes and launches.
  const std::vector<ResultRow> rows = result_rows_of(work.path(), work.runs);
  write_sweep_tables(work.path(), rows, work.sweep.fit_unresolved);
  remove_launch_locks(work.path());
  work.dir.commit();
  fmt::print("{}: {} runs ({} rows) on {}; results in {}\n", work.sweep.name, work.runs.size(), rows.size(), work.backend,
             work.dir.target().string());
}

}  // namespace dustagg::app
