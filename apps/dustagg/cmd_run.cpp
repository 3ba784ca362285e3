// `dustagg run SCENE.toml`: simulate a scene; write trajectory.h5 (H5MD), trajectory.xdmf (ParaView)
// and summary.json into a new output directory, which appears only when the run has finished.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <filesystem>
#include <fstream>
#include <optional>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "analysis_report.hpp"
#include "commands.hpp"
#include "experiments/pair_collision.hpp"
#include "io/atomic_output.hpp"
#include "io/checkpoint.hpp"
#include "io/h5md_writer.hpp"
#include "io/xdmf.hpp"
#include "option_checks.hpp"
#include "physics/contact_law.hpp"
#include "scene/scene.hpp"
#include "version.hpp"

namespace dustagg::app {
namespace {

struct RunOptions {
  std::string scene;
  std::vector<std::string> overrides;
  std::string backend;
  std::string output;
  std::string resume;
  std::int64_t checkpoint_every = 0;  // 0: every tenth of the run
  std::int64_t stop_after = 0;        // testing: stop after this many steps as if killed
  std::vector<std::int64_t> inject_nan;  // testing: {step, particle}: the velocity becomes NaN after that step
  bool overwrite = false;
};

// A live status line on a terminal, plain lines every 10 % otherwise (both on stderr).
class Progress {
 public:
  explicit Progress(std::int64_t total) : total_(total), tty_(::isatty(2) != 0), start_(clock::now()), last_(start_) {}

  void update(const Engine& engine, std::size_t contacts) {
    const std::int64_t step = engine.step_count();
    const auto now = clock::now();
    const bool decile = step * 10 / total_ != (step - 1) * 10 / total_;
    if (!(tty_ ? now - last_ > std::chrono::milliseconds(500) || step == total_ : decile)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = step / std::max(elapsed, 1e-9);
    const std::string line = fmt::format("step {}/{}  t = {:.4g} s  {:.0f} steps/s  {} contacts  ETA {:.0f} s", step, total_,
                                         engine.time_s(), rate, contacts, (total_ - step) / std::max(rate, 1e-9));
    if (tty_) std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), step == total_ ? "\n" : "");
    else std::fprintf(stderr, "%s\n", line.c_str());
  }

 private:
  using clock = std::chrono::steady_clock;
  std::int64_t total_;
  bool tty_;
  clock::time_point start_, last_;
};

void run_scene(const RunOptions& o) {
  namespace fs = std::filesystem;
  const bool resuming = !o.resume.empty();
  if (resuming && (!o.scene.empty() || !o.overrides.empty() || !o.backend.empty() || !o.output.empty()))
    throw std::invalid_argument("--resume DIR takes no scene, --set, --backend or --output: they come from the checkpoint");
  if (!resuming && o.scene.empty()) throw std::invalid_argument("give a scene file, or --resume DIR");

  // What the run is: from the command line, or, on resume, from the checkpoint of the interrupted run.
  CheckpointInfo info;
  std::optional<EngineState> restored;
  std::optional<StagedDirectory> staged;
  if (resuming) {
    staged.emplace(StagedDirectory::resume(o.resume));
    restored = read_checkpoint((staged->staging() / "checkpoint.h5").string(), info);
    if (!fs::exists(info.scene_path) || file_text(info.scene_path) != info.scene_text)  // a missing scene has changed too
      throw std::runtime_error(fmt::format("scene '{}' has changed since the run started; resume needs the same scene", info.scene_path));
  } else {
    info.scene_path = o.scene;
    info.overrides = o.overrides;
    if (!o.backend.empty()) info.overrides.push_back("run.backend=\"" + o.backend + "\"");
  }
  const Scene scene = load_scene(info.scene_path, info.overrides);  // names a missing or bad scene first
  if (!resuming) info.scene_text = file_text(o.scene);
  const EngineFactory factory = engine_factory(scene.backend);  // refuses an unknown backend before any work
  info.backend = scene.backend;
  if (!resuming)
    staged.emplace(StagedDirectory::resumable(o.output.empty() ? scene.name + "-output" : o.output, o.overwrite,
                                              {fs::path(o.scene), fs::path(scene.sample_file)}));
  const fs::path trajectory = staged->staging() / "trajectory.h5", snapshot = staged->staging() / "trajectory.h5.at-checkpoint";
  const std::int64_t checkpoint_every = o.checkpoint_every > 0 ? o.checkpoint_every : std::max<std::int64_t>(1, scene.steps / 10);

  const Ensemble ensemble = build_ensemble(scene);
  if (ensemble.unused_sample_speed_m_s > 0.0 && !restored)
    std::fprintf(stderr, "dustagg: warning: sample file '%s' holds velocities (up to %.3g m/s); a run starts its sample at rest "
                 "(to continue a run with its velocities and contacts, use --resume)\n", scene.sample_file.c_str(),
                 ensemble.unused_sample_speed_m_s);
  const Particles& particles = ensemble.particles;
  EngineConfig config{scene.material, scene.effects, scene.dt_s, 12, ensemble.walls, {}, member_groups(ensemble)};
  std::unique_ptr<Engine> engine = factory(config, particles);
  std::optional<H5mdWriter> writer;
  if (restored) {
    engine->restore(*restored);
    // The trajectory as it was at the checkpoint; frames written after it are dropped.
    fs::copy_file(snapshot, trajectory, fs::copy_options::overwrite_existing);
    writer.emplace(H5mdWriter::append(trajectory.string(), info.frames_written));
  } else {
    std::string overrides;
    for (const std::string& assignment : scene.overrides) overrides += assignment + "\n";
    RunParameters params{{{"command", "run"}, {"scene", scene.source}, {"scene_toml", scene.effective_toml},
                          {"overrides", overrides}, {"name", scene.name}, {"backend", engine->name()},
                          {"precision", "double"}, {"version", version_string}, {"units", "SI"}},
                         {{"dt_s", scene.dt_s}, {"radius_m", scene.material.radius_m}},
                         {{"projectile_seed", static_cast<std::int64_t>(scene.seed)}, {"steps", scene.steps},
                          {"output_every", scene.output_every}}};
    // What analyze and a scene's [sample] file need to read the trajectory as the sample it is: its kind
    // and, for cakes, the bottom wall (the first wall, normal +y, when the scene has walls).
    params.text.emplace_back("kind", scene.generator ? scene.generator->kind : "loaded");
    if (scene.generator) params.integers.emplace_back("seed", static_cast<std::int64_t>(scene.generator->seed));  // the sample's
    params.integers.emplace_back("walls", static_cast<std::int64_t>(ensemble.walls.size()));
    if (!ensemble.walls.empty() && ensemble.walls.front().normal == Vec3::UnitY())
      params.numbers.emplace_back("floor_y_m", ensemble.walls.front().point_m.y());
    writer.emplace(trajectory.string(), particles.size(), params);
  }
  const auto write_frame = [&] { writer->write_frame(engine->step_count(), engine->time_s(), engine->particles(), engine->energies()); };
  const auto checkpoint = [&] {
    writer->flush();
    const fs::path copy = staged->staging() / ".trajectory.h5.copy";
    fs::copy_file(trajectory, copy, fs::copy_options::overwrite_existing);
    fs::rename(copy, snapshot);
    info.frames_written = writer->frames();
    info.max_compression_m = std::max(info.max_compression_m, engine->peak_compression_m());
    write_checkpoint((staged->staging() / "checkpoint.h5").string(), engine->state(), info);
    if (engine->step_count() > 0) staged->mark_resumable();  // resuming from step 0 would only start again
  };
  if (!restored) {
    info.initial_energies = engine->group_energies();
    info.max_contacts = engine->contact_count();
    write_frame();
    checkpoint();  // with the first evaluation's peak compression
  }
  Progress progress(scene.steps);
  double contact_updates = 0.0;  // of this invocation, for its throughput
  const std::int64_t first_step = engine->step_count();
  const auto start = std::chrono::steady_clock::now();
  while (engine->step_count() < scene.steps) {
    try {
      engine->step();
      if (o.inject_nan.size() == 2 && engine->step_count() == o.inject_nan[0]) {
        EngineState s = engine->state();
        s.particles.velocity_m_s.at(static_cast<std::size_t>(o.inject_nan[1])).x() = std::nan("");
        engine->restore(s);
      }
    } catch (const NonFiniteState& e) {
      throw std::runtime_error(fmt::format("{}; the last good checkpoint is in {} (step {})", e.what(),
                                           staged->staging().string(), (engine->step_count() / checkpoint_every) * checkpoint_every));
    }
    const std::size_t contacts = engine->contact_count();
    contact_updates += static_cast<double>(contacts);
    info.max_contacts = std::max(info.max_contacts, contacts);
    const std::int64_t step = engine->step_count();
    if (step % scene.output_every == 0 || step == scene.steps) write_frame();
    if (step % checkpoint_every == 0 && step < scene.steps) checkpoint();
    progress.update(*engine, contacts);
    if (o.stop_after > 0 && step - first_step >= o.stop_after) {
      std::fprintf(stderr, "dustagg: stopped after %lld steps as asked; continue with --resume %s\n",
                   static_cast<long long>(step - first_step), staged->target().string().c_str());
      std::exit(3);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  info.max_compression_m = std::max(info.max_compression_m, engine->peak_compression_m());
  writer->close();
  write_xdmf((staged->staging() / "trajectory.h5").string(), (staged->staging() / "trajectory.xdmf").string());
  if (!ensemble.walls.empty())
    write_walls_xdmf((staged->staging() / "trajectory.h5").string(), (staged->staging() / "walls.xdmf").string(), ensemble.walls);
  fs::remove(snapshot);
  fs::remove(staged->staging() / "checkpoint.h5");

  // Over the whole run, through resumes: a ledger carries the dissipation since step 0, so its total stays
  // the initial energy up to the integrator's error; each member (particle group) balances on its own.
  const std::vector<EnergyLedger> final_energies = engine->group_energies();
  const EnergyLedger initial_energy = sum_of(info.initial_energies), final_energy = sum_of(final_energies);
  const auto residual_of = [](const EnergyLedger& initial, const EnergyLedger& final) {
    return (final.total() - initial.total()) / std::max(1e-300, std::fabs(initial.total()));
  };
  const double residual = residual_of(initial_energy, final_energy);
  std::vector<std::string> warnings;
  const auto check_balance = [&](double off, const std::string& whose) {
    if (std::fabs(off) > max_energy_residual)  // the bound of pair collisions (experiments/pair_collision.hpp)
      warnings.push_back(fmt::format("under-resolved: the energy balance{} is off by {:.3g} % of the initial energy (more than {:g} %); "
                                     "lower run.dt_s", whose, 100.0 * std::fabs(off), 100.0 * max_energy_residual));
  };
  check_balance(residual, "");
  // Per member: particles, contacts and energies (members never touch, so contacts split cleanly).
  nlohmann::json members = nlohmann::json::array();
  {
    const auto member_of = [&](std::size_t i) {
      return static_cast<int>(std::upper_bound(ensemble.first.begin(), ensemble.first.end(), i) - ensemble.first.begin()) - 1;
    };
    std::vector<std::size_t> contacts(scene.members, 0);
    for (const ContactSnapshot& c : engine->contacts()) ++contacts[member_of(static_cast<std::size_t>(c.i))];
    for (int m = 0; m < scene.members; ++m) {
      const double member_residual = residual_of(info.initial_energies.at(m), final_energies.at(m));
      if (scene.members > 1) check_balance(member_residual, fmt::format(" of member {}", m));
      members.push_back({{"member", m}, {"first_particle", ensemble.first[m]}, {"particles", ensemble.first[m + 1] - ensemble.first[m]},
                         {"contacts", contacts[m]},
                         {"energy_J", {{"at_start", energy_report(info.initial_energies[m])}, {"final", energy_report(final_energies[m])},
                                       {"balance_residual", member_residual}}},
                         {"sample_seed", scene.generator ? scene.generator->seed + m : 0}, {"projectile_seed", scene.seed + m}});
    }
  }
  const std::int64_t steps_here = engine->step_count() - first_step;
  const nlohmann::json summary{
      {"scene", scene.source}, {"overrides", scene.overrides}, {"name", scene.name}, {"backend", engine->name()},
      {"device", engine->name() == "kokkos-cuda" || engine->name() == "kokkos-hip" ? "GPU" : "host CPU"},
      {"precision", "double"}, {"version", version_string}, {"seed", scene.seed},
      {"particles", particles.size()}, {"steps", engine->step_count()}, {"resumed_from_step", restored ? restored->step : 0},
      {"dt_s", scene.dt_s}, {"simulated_time_s", engine->time_s()}, {"wall_time_s", wall},
      {"particle_steps_per_s", particles.size() * static_cast<double>(steps_here) / wall},
      {"contact_updates_per_s", contact_updates / wall},
      {"contacts", {{"final", engine->contact_count()}, {"max", info.max_contacts}, {"max_compression_m", info.max_compression_m},
                    {"max_compression_over_delta0", info.max_compression_m / engine_sphere_law(config).delta0_m}}},
      {"walls", config.walls.size()}, {"bytes_per_particle", engine->bytes_per_particle()}, {"bytes_per_contact", engine->bytes_per_contact()},
      {"energy_J", {{"at_start", energy_report(initial_energy)}, {"final", energy_report(final_energy)},
                    {"balance_residual", residual}}},
      {"warnings", warnings},
      {"frames", writer->frames()}, {"members", members}};
  for (const std::string& warning : warnings) std::fprintf(stderr, "dustagg: warning: %s\n", warning.c_str());
  std::ofstream(staged->staging() / "summary.json") << summary.dump(2) << "\n";
  // The scene as run: the file with every --set applied, to rerun it as it was.
  std::ofstream(staged->staging() / "scene.toml")
      << fmt::format("# The scene of this run: {} with {} --set override(s) applied; relative paths in it are relative to\n# {}\n",
                     scene.source, scene.overrides.size(), fs::absolute(scene.source).parent_path().string())
      << scene.effective_toml << "\n";
  staged->commit();
  fmt::print("{}: {} steps of {} particles on {} in {:.3g} s ({:.3g} particle-steps/s); output in {}\n", scene.name,
             steps_here, particles.size(), engine->name(), wall, summary["particle_steps_per_s"].get<double>(),
             staged->target().string());
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Simulate a scene (TOML): trajectory, XDMF sidecar and summary");
  cmd->add_option("scene", o->scene, "Scene file (see examples/)");
  cmd->add_option("--set", o->overrides, "Override a scene value: SECTION.KEY=VALUE (repeatable)");
  cmd->add_option("--backend", o->backend, "Engine (default: the scene's run.backend)");
  cmd->add_option("--output", o->output, "Output directory to create (default: <scene name>-output)");
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing output directory (or interrupted run)");
  cmd->add_option("--resume", o->resume, "Continue the interrupted run whose output directory this was");
  cmd->add_option("--checkpoint-every", o->checkpoint_every, "Steps between checkpoints (default: a tenth of the run)")
      ->check(positive_whole_number);
  cmd->add_option("--stop-after", o->stop_after, "Stop after this many steps as if interrupted (for testing resume)")
      ->check(positive_whole_number);
  cmd->add_option("--inject-nan", o->inject_nan, "Testing: make PARTICLE's velocity NaN after STEP (STEP PARTICLE)")
      ->expected(2);
  cmd->callback([o] { run_scene(*o); });
}

}  // namespace dustagg::app
