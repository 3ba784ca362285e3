// `dustagg pair`: a two-monomer collision in the centre-of-mass frame, or the sticking velocity.
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "analysis_report.hpp"
#include "commands.hpp"
#include "io/atomic_output.hpp"
#include "io/h5md_writer.hpp"
#include "option_checks.hpp"
#include "physics/characteristic.hpp"
#include "version.hpp"

namespace dustagg::app {
namespace {

struct PairOptions {
  double speed_m_s = 0.0;
  bool speed_given = false;
  double offset = 0.0;
  std::string damping = "viscoelastic";
  std::optional<double> dt_s;  // default P_s / 40
  std::string material_file;
  std::string output_dir;
  bool overwrite = false;
  int output_every = 10;
  bool json = false;
  bool sticking_velocity = false;
  bool no_rolling = false, no_sliding = false, no_twisting = false;
  std::string backend = "reference";
};

PairCollisionSetup make_setup(const PairOptions& o) {
  PairCollisionSetup setup;
  setup.engine.material = material_from_option(o.material_file);
  setup.engine.effects.damping = damping_model_named(o.damping);
  setup.engine.effects.rolling = !o.no_rolling;
  setup.engine.effects.sliding = !o.no_sliding;
  setup.engine.effects.twisting = !o.no_twisting;
  setup.engine.dt_s = o.dt_s.value_or(characteristic_scales(setup.engine.material).dt_default_s);
  setup.speed_m_s = o.sticking_velocity ? 1.0 : o.speed_m_s;
  setup.offset = o.offset;
  return setup;
}

nlohmann::json optional_number(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json report(const PairOptions& o, const PairCollisionSetup& setup, const PairCollisionResult& r) {
  nlohmann::json energy = energy_report(r.energy);
  energy["initial"] = r.initial_energy_J;
  return {{"outcome", r.stuck ? "stick" : "bounce"},
          {"restitution", optional_number(r.restitution)},
          {"contact_duration_s", optional_number(r.contact_duration_s)},
          {"angular_speed_out_rad_s", r.angular_speed_out_rad_s},
          {"energy_J", energy},
          {"speed_m_s", setup.speed_m_s},
          {"offset", setup.offset},
          {"dt_s", setup.engine.dt_s},
          {"damping", o.damping},
          {"material", setup.engine.material.name},
          {"backend", o.backend},
          {"settled", r.settled},
          {"peak_compression_m", r.peak_compression_m},
          {"steps", r.steps},
          {"steps_in_contact", r.steps_in_contact},
          {"energy_residual", energy_residual(r)},
          {"warnings", resolution_warnings(r)},
          {"simulated_time_s", r.duration_s},
          {"version", version_string}};
}

void print_text(const nlohmann::json& j) {
  const auto number_or_dash = [](const nlohmann::json& v, const char* fmt_spec) {
    return v.is_null() ? std::string("-") : fmt::format(fmt::runtime(fmt_spec), v.get<double>());
  };
  fmt::print("outcome             {}\n", j["outcome"].get<std::string>());
  fmt::print("speed               {:.6g} m/s, offset {:.3g}, dt {:.4g} s, damping {}\n", j["speed_m_s"].get<double>(),
             j["offset"].get<double>(), j["dt_s"].get<double>(), j["damping"].get<std::string>());
  fmt::print("restitution         {}\n", number_or_dash(j["restitution"], "{:.6f}"));
  fmt::print("contact duration    {} s\n", number_or_dash(j["contact_duration_s"], "{:.6g}"));
  fmt::print("angular speed out   {:.6g}, {:.6g} rad/s\n", j["angular_speed_out_rad_s"][0].get<double>(),
             j["angular_speed_out_rad_s"][1].get<double>());
  fmt::print("energy (J):\n");
  for (const auto& [name, value] : j["energy_J"].items()) fmt::print("  {:<24}{: .6e}\n", name, value.get<double>());
}

RunParameters run_parameters(const PairOptions& o, const PairCollisionSetup& setup) {
  const Material& m = setup.engine.material;
  return {{{"command", "pair"}, {"damping", o.damping}, {"backend", o.backend}, {"material", m.name},
           {"precision", "double"}, {"version", version_string}, {"units", "SI"}},
          {{"speed_m_s", setup.speed_m_s}, {"offset", setup.offset}, {"dt_s", setup.engine.dt_s}, {"radius_m", m.radius_m},
           {"density_kg_m3", m.density_kg_m3}, {"surface_energy_J_m2", m.surface_energy_J_m2},
           {"youngs_modulus_Pa", m.youngs_modulus_Pa}, {"poisson_ratio", m.poisson_ratio},
           {"critical_rolling_displacement_m", m.critical_rolling_displacement_m},
           {"viscoelastic_time_s", m.viscoelastic_time_s}, {"constant_damping_kg_s", m.constant_damping_kg_s},
           {"rolling_modifier", m.rolling_modifier}, {"sliding_modifier", m.sliding_modifier},
           {"twisting_modifier", m.twisting_modifier}},
          {{"rolling", setup.engine.effects.rolling}, {"sliding", setup.engine.effects.sliding},
           {"twisting", setup.engine.effects.twisting},
           {"twisting_stiffness_half_shear", m.twisting_stiffness == TwistingStiffness::half_shear}}};
}

void run_pair(const PairOptions& o) {
  if (o.sticking_velocity == o.speed_given)
    throw std::invalid_argument("give exactly one of --speed V and --sticking-velocity");
  PairCollisionSetup setup = make_setup(o);
  validate(setup);
  const EngineFactory factory = engine_factory(o.backend);

  if (o.sticking_velocity) {
    if (!o.output_dir.empty()) throw std::invalid_argument("--output is not used with --sticking-velocity");
    const StickingVelocity v = find_sticking_velocity(setup, factory);
    const nlohmann::json j{{"sticking_velocity_m_s", v.highest_sticking_m_s},
                           {"bracket_m_s", {v.highest_sticking_m_s, v.lowest_bouncing_m_s}},
                           {"offset", setup.offset}, {"dt_s", setup.engine.dt_s}, {"damping", o.damping},
                           {"material", setup.engine.material.name}, {"backend", o.backend}};
    if (o.json) std::cout << j.dump() << "\n";
    else fmt::print("sticking velocity   {:.6g} m/s (sticks below, bounces above {:.6g} m/s)\n",
                    v.highest_sticking_m_s, v.lowest_bouncing_m_s);
    return;
  }

  std::unique_ptr<StagedDirectory> staged;
  std::unique_ptr<H5mdWriter> writer;
  StepObserver observe;
  // Every output_every-th step, and the final state whatever its step (kept from the last step seen).
  struct Frame {
    std::int64_t step = -1;
    double time_s = 0.0;
    Particles particles;
    EnergyLedger energy;
  } last_seen;
  std::int64_t last_written = -1;
  const auto write = [&](const Frame& f) {
    writer->write_frame(f.step, f.time_s, f.particles, f.energy);
    last_written = f.step;
  };
  if (!o.output_dir.empty()) {
    staged = std::make_unique<StagedDirectory>(o.output_dir, o.overwrite, std::vector<std::filesystem::path>{o.material_file});
    writer = std::make_unique<H5mdWriter>((staged->staging() / "trajectory.h5").string(), 2, run_parameters(o, setup));
    observe = [&, every = o.output_every](const Engine& engine) {
      last_seen = {engine.step_count(), engine.time_s(), engine.particles(), engine.energies()};
      if (last_seen.step % every == 0) write(last_seen);
    };
  }
  const PairCollisionResult result = run_pair_collision(setup, factory, observe);
  const nlohmann::json j = report(o, setup, result);
  if (staged) {
    if (last_written != last_seen.step) write(last_seen);
    writer->close();
    std::ofstream(staged->staging() / "summary.json") << j.dump(2) << "\n";
    staged->commit();
  }
  for (const std::string& warning : resolution_warnings(result)) std::fprintf(stderr, "dustagg: warning: %s\n", warning.c_str());
  if (o.json) std::cout << j.dump() << "\n";
  else print_text(j);
}

}  // namespace

void add_pair_command(CLI::App& app) {
  auto options = std::make_shared<PairOptions>();
  CLI::App* cmd = app.add_subcommand("pair", "Collide two monomers in their centre-of-mass frame");
  CLI::Option* speed = cmd->add_option("--speed", options->speed_m_s, "Relative speed of approach in m/s");
  cmd->add_option("--offset", options->offset, "Impact parameter in units of the contact distance 2r, in [0, 1)");
  cmd->add_option("--damping", options->damping, "Normal damping model")
      ->check(CLI::IsMember(damping_model_names()));
  cmd->add_option("--dt", options->dt_s, "Time step in s (default P_s/40; at most 0.05 P_s)");
  cmd->add_option("--material", options->material_file, "Material file (TOML with units); default: silicate");
  cmd->add_option("--output", options->output_dir, "Write trajectory.h5 (H5MD) and summary.json into this new directory");
  cmd->add_flag("--overwrite", options->overwrite, "Replace an existing --output directory");
  cmd->add_option("--output-every", options->output_every, "Steps between trajectory frames")
      ->check(positive_whole_number);
  cmd->add_flag("--json", options->json, "Print the report as one JSON object");
  cmd->add_flag("--sticking-velocity", options->sticking_velocity,
                "Find the highest relative speed at which the pair sticks (bisection to 0.1 %)");
  cmd->add_flag("--no-rolling", options->no_rolling, "Switch rolling resistance off");
  cmd->add_flag("--no-sliding", options->no_sliding, "Switch sliding resistance off");
  cmd->add_flag("--no-twisting", options->no_twisting, "Switch twisting resistance off");
  cmd->add_option("--backend", options->backend, "Engine to run")->check(CLI::IsMember(available_backends()));
  cmd->callback([options, speed] {
    options->speed_given = speed->count() > 0;
    run_pair(*options);
  });
}

}  // namespace dustagg::app
