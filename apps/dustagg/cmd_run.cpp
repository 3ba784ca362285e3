// `dustagg run SCENE.toml`: simulate a scene; write trajectory.h5 (H5MD), trajectory.xdmf (ParaView)
// and summary.json into a new output directory, which appears only when the run has finished.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "commands.hpp"
#include "io/atomic_output.hpp"
#include "io/h5md_writer.hpp"
#include "io/xdmf.hpp"
#include "scene/scene.hpp"
#include "version.hpp"

namespace dustagg::app {
namespace {

struct RunOptions {
  std::string scene;
  std::vector<std::string> overrides;
  std::string backend;
  std::string output;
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

nlohmann::json energy_json(const EnergyLedger& e) {
  nlohmann::json j;
  for (const auto& [name, value] : e.channels()) j[name] = value;
  j["total"] = e.total();
  return j;
}

void run_scene(const RunOptions& o) {
  std::vector<std::string> overrides = o.overrides;
  if (!o.backend.empty()) overrides.push_back("run.backend=\"" + o.backend + "\"");
  const Scene scene = load_scene(o.scene, overrides);
  const EngineFactory factory = engine_factory(scene.backend);  // refuses an unknown backend before any work
  StagedDirectory staged(o.output.empty() ? scene.name + "-output" : o.output, o.overwrite);

  const Particles particles = build_particles(scene);
  EngineConfig config{scene.material, scene.effects, scene.dt_s, 12};
  std::unique_ptr<Engine> engine = factory(config, particles);
  RunParameters params{{{"command", "run"}, {"scene", scene.source}, {"name", scene.name}, {"backend", engine->name()},
                        {"precision", "double"}, {"version", version_string}, {"units", "SI"}, {"seed", std::to_string(scene.seed)}},
                       {{"dt_s", scene.dt_s}, {"steps", static_cast<double>(scene.steps)},
                        {"output_every", static_cast<double>(scene.output_every)}, {"radius_m", scene.material.radius_m}}};
  H5mdWriter writer((staged.staging() / "trajectory.h5").string(), particles.size(), params);
  std::vector<double> frame_times;
  const auto write_frame = [&] {
    writer.write_frame(engine->step_count(), engine->time_s(), engine->particles(), engine->energies());
    frame_times.push_back(engine->time_s());
  };
  write_frame();
  const EnergyLedger initial = engine->energies();
  Progress progress(scene.steps);
  std::size_t max_contacts = engine->contacts().size();
  double contact_updates = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t k = 0; k < scene.steps; ++k) {
    engine->step();
    const std::size_t contacts = engine->contacts().size();
    contact_updates += static_cast<double>(contacts);
    max_contacts = std::max(max_contacts, contacts);
    if (engine->step_count() % scene.output_every == 0 || k + 1 == scene.steps) write_frame();
    progress.update(*engine, contacts);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  writer.close();
  write_xdmf((staged.staging() / "trajectory.xdmf").string(), "trajectory.h5", particles.size(), frame_times);

  const EnergyLedger final_energy = engine->energies();
  const nlohmann::json summary{
      {"scene", scene.source}, {"name", scene.name}, {"backend", engine->name()},
      {"device", engine->name() == "kokkos-cuda" || engine->name() == "kokkos-hip" ? "GPU" : "host CPU"},
      {"precision", "double"}, {"version", version_string}, {"seed", scene.seed},
      {"particles", particles.size()}, {"steps", engine->step_count()}, {"dt_s", scene.dt_s},
      {"simulated_time_s", engine->time_s()}, {"wall_time_s", wall},
      {"particle_steps_per_s", particles.size() * static_cast<double>(scene.steps) / wall},
      {"contact_updates_per_s", contact_updates / wall},
      {"contacts", {{"final", engine->contacts().size()}, {"max", max_contacts}}},
      {"bytes_per_particle", engine->bytes_per_particle()}, {"bytes_per_contact", engine->bytes_per_contact()},
      {"energy_J", {{"initial", energy_json(initial)}, {"final", energy_json(final_energy)},
                    {"balance_residual", (final_energy.total() - initial.total()) / std::max(1e-300, std::fabs(initial.total()))}}},
      {"frames", frame_times.size()}};
  std::ofstream(staged.staging() / "summary.json") << summary.dump(2) << "\n";
  staged.commit();
  fmt::print("{}: {} steps of {} particles on {} in {:.3g} s ({:.3g} particle-steps/s); output in {}\n", scene.name,
             scene.steps, particles.size(), engine->name(), wall, summary["particle_steps_per_s"].get<double>(),
             staged.target().string());
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Simulate a scene (TOML): trajectory, XDMF sidecar and summary");
  cmd->add_option("scene", o->scene, "Scene file (see examples/)")->required();
  cmd->add_option("--set", o->overrides, "Override a scene value: SECTION.KEY=VALUE (repeatable)");
  cmd->add_option("--backend", o->backend, "Engine (default: the scene's run.backend)");
  cmd->add_option("--output", o->output, "Output directory to create (default: <scene name>-output)");
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing output directory");
  cmd->callback([o] { run_scene(*o); });
}

}  // namespace dustagg::app
