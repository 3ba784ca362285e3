// `dustagg erode SWEEP.toml [--backend B] [--output DIR]`: every run of an erosion sweep, one result
// file per finished run (so `--resume DIR` redoes nothing that finished), then the results table
// (CSV, HDF5) and the fits. The directory appears under its name only when the sweep is complete.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <tuple>

#include "commands.hpp"
#include "erosion/results.hpp"
#include "io/atomic_output.hpp"
#include "io/sample_io.hpp"
#include "option_checks.hpp"
#include "version.hpp"

namespace dustagg::app {
namespace {

namespace fs = std::filesystem;

struct ErodeOptions {
  std::string sweep, backend, output, resume;
  bool overwrite = false, dry_run = false;
  int stop_after_runs = 0;
  int members_per_launch = 0;  // 0: the sweep's run.members_per_launch
};

void write_text(const fs::path& path, const std::string& text) {
  StagedFile staged(path, /*overwrite=*/true);
  std::ofstream(staged.staging()) << text;
  staged.commit();
}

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

// Each target built once (its first seed), as its runs will build it, before any run: what only the
// sample can tell (a cut that leaves too little) is found at once, not hours into the sweep.
std::vector<std::pair<std::string, std::size_t>> build_targets(const Sweep& sweep, const std::vector<SweepRun>& runs) {
  std::vector<std::pair<std::string, std::size_t>> sizes;
  for (std::size_t t = 0; t < sweep.targets.size(); ++t) {
    const auto first = std::find_if(runs.begin(), runs.end(), [t](const SweepRun& r) { return r.target == static_cast<int>(t); });
    sizes.emplace_back(fmt::format("{} (seed {})", sweep.targets[t].name, first->seed),
                       sweep_target_sample(sweep, *first).position_m.size());
  }
  return sizes;
}

void run_sweep(const ErodeOptions& o) {
  const bool resuming = !o.resume.empty();
  if (resuming && (!o.sweep.empty() || !o.output.empty() || !o.backend.empty()))
    throw std::invalid_argument("--resume DIR takes no sweep file, --backend or --output: they come from DIR");
  if (!resuming && o.sweep.empty()) throw std::invalid_argument("give a sweep file, or --resume DIR");
  std::optional<StagedDirectory> staged;
  Sweep sweep;
  std::string backend;
  if (resuming) {
    staged.emplace(StagedDirectory::resume(o.resume));
    SweepOutput output = sweep_of_output(staged->staging());
    sweep = std::move(output.sweep);
    backend = output.backend;
  } else {
    sweep = load_sweep(o.sweep);  // every problem of the file is reported here, before any run
    if (o.dry_run) {
      const std::vector<SweepRun> runs = sweep_runs(sweep);
      fmt::print("{}: {} runs ({} barrage{} each), protocol {}\n", sweep.name, runs.size(), sweep.barrages,
                 sweep.barrages == 1 ? "" : "s", protocol_name(sweep.protocol));
      for (const auto& [name, size] : build_targets(sweep, runs)) fmt::print("  target {}: {} monomers\n", name, size);
      for (const SweepRun& run : runs) fmt::print("  {}\n", run.id);
      return;
    }
    build_targets(sweep, sweep_runs(sweep));
    const std::vector<std::string> available = available_backends();
    backend = !o.backend.empty() ? o.backend : !sweep.backend.empty() ? sweep.backend : available.back();
    engine_factory(backend);  // refuses an unknown backend now
    std::vector<fs::path> inputs{o.sweep};
    for (const SweepTarget& t : sweep.targets) inputs.emplace_back(t.sample.file);
    staged.emplace(StagedDirectory::resumable(o.output.empty() ? sweep.name + "-erosion" : o.output, o.overwrite, inputs));
    fs::copy_file(o.sweep, staged->staging() / "sweep.toml", fs::copy_options::overwrite_existing);
    write_text(staged->staging() / "sweep_info.json",
               nlohmann::json{{"source", fs::absolute(o.sweep).string()},
                              {"base_dir", fs::absolute(o.sweep).parent_path().string()},
                              {"backend", backend},
                              {"version", version_string}}
                   .dump(2));
  }
  const EngineFactory factory = engine_factory(backend);
  const fs::path runs_dir = staged->staging() / "runs";
  fs::create_directories(runs_dir);
  const std::vector<SweepRun> runs = sweep_runs(sweep);
  std::vector<ResultRow> rows;
  std::vector<SweepRun> pending;
  for (const SweepRun& run : runs) {
    const fs::path result_file = runs_dir / (run.id + ".json");
    if (fs::exists(result_file))  // finished before an interruption
      for (const ResultRow& row : read_run_file(result_file.string())) rows.push_back(row);
    else
      pending.push_back(run);
  }
  // Runs on the same target (same target, variant and seed: the same cake and walls) next to each other,
  // so that the runs of a launch can share one engine.
  std::stable_sort(pending.begin(), pending.end(), [](const SweepRun& a, const SweepRun& b) {
    return std::tie(a.target, a.variant, a.seed) < std::tie(b.target, b.variant, b.seed);
  });
  const std::size_t per_launch = static_cast<std::size_t>(o.members_per_launch > 0 ? o.members_per_launch : sweep.members_per_launch);
  std::size_t done_now = 0;
  const auto started = std::chrono::steady_clock::now();
  for (std::size_t first = 0; first < pending.size(); first += per_launch) {
    const std::vector<SweepRun> batch(pending.begin() + first, pending.begin() + std::min(pending.size(), first + per_launch));
    std::string ids;
    for (const SweepRun& run : batch) ids += (ids.empty() ? "" : ", ") + run.id;
    std::fprintf(stderr, "dustagg erode: runs %zu-%zu of the %zu left on %s: %s\n", first + 1, first + batch.size(),
                 pending.size(), backend.c_str(), ids.c_str());
    const std::vector<ExperimentResult> results =
        run_experiments(sweep, batch, factory, [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); });
    for (std::size_t k = 0; k < batch.size(); ++k) {
      const SweepRun& run = batch[k];
      const ExperimentResult& result = results[k];
      if (run.seed == sweep.seeds.front()) {  // pictures of the first seed of each point
        const Material& mat = sweep.variants[run.variant].material;
        write_picture_sample(runs_dir / (run.id + ".before.h5"), result.before, mat);
        write_picture_sample(runs_dir / (run.id + ".after.h5"), body_after(result), mat);
      }
      const std::vector<ResultRow> new_rows = result_rows(sweep, run, result, backend);
      write_run_file((runs_dir / (run.id + ".json")).string(), new_rows);  // last: a run counts as finished only with its file
      staged->mark_resumable();
      rows.insert(rows.end(), new_rows.begin(), new_rows.end());
    }
    done_now += batch.size();
    if (o.stop_after_runs > 0 && done_now >= static_cast<std::size_t>(o.stop_after_runs) && first + batch.size() < pending.size()) {
      std::fprintf(stderr, "dustagg erode: stopped after %zu runs as asked; continue with --resume %s\n", done_now,
                   staged->target().string().c_str());
      std::exit(3);
    }
  }
  // The table in the sweep's run order, however the runs were split across invocations and launches.
  std::vector<ResultRow> ordered;
  for (const SweepRun& run : runs)
    for (const ResultRow& row : rows)
      if (row.text("run") == run.id) ordered.push_back(row);
  rows = std::move(ordered);
  write_results_csv((staged->staging() / "results.csv").string(), rows);
  write_results_h5((staged->staging() / "results.h5").string(), rows);
  const SweepFits fits = fit_sweep(rows, sweep.fit_unresolved);
  std::size_t left_out = 0;
  for (const EpsilonFit& f : fits.epsilon) left_out += f.left_out;
  if (left_out > 0)
    std::fprintf(stderr, "dustagg erode: warning: %zu barrage(s) left out of the fits: they ended at run.max_duration with projectiles "
                 "that never reached the target (column unresolved_projectile_monomers); lengthen the runs, or set "
                 "run.fit_unresolved = true to fit them anyway\n", left_out);
  write_fits((staged->staging() / "fits.json").string(), (staged->staging() / "fits.csv").string(), fits);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  staged->commit();
  fmt::print("{}: {} runs ({} rows) on {}, {:.3g} s in this invocation; results in {}\n", sweep.name, runs.size(), rows.size(),
             backend, wall, staged->target().string());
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
  cmd->add_flag("--dry-run", o->dry_run, "Check the sweep file and list its runs without running them");
  cmd->add_option("--members-per-launch", o->members_per_launch,
                 "Runs advanced together by one engine (default: the sweep's run.members_per_launch); results do not change")
      ->check(positive_whole_number);
  cmd->add_option("--stop-after-runs", o->stop_after_runs, "Stop after this many runs as if interrupted (for testing resume)")
      ->check(positive_whole_number);
  cmd->callback([o] { run_sweep(*o); });
}

}  // namespace dustagg::app
