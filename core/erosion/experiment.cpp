#include "erosion/experiment.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <map>

namespace dustagg {

namespace {
// Appends projectiles at rest in every history: no contacts, no forces yet, no wall contacts.
void append_projectiles(EngineState& s, const Particles& projectiles, std::size_t walls) {
  for (std::size_t p = 0; p < projectiles.size(); ++p) {
    s.particles.add(projectiles.position_m[p], projectiles.velocity_m_s[p]);
    s.force_N.push_back(Vec3::Zero());
    s.torque_Nm.push_back(Vec3::Zero());
    for (std::size_t w = 0; w < walls; ++w) s.wall_contacts.push_back(WallContact());
  }
}
}  // namespace

namespace {

// One run's series of barrages in progress: the body it hits, its walls and the state it continues from.
struct Series {
  const SweepRun* run = nullptr;
  bool cake = false;
  TargetBody body;
  ProjectileOptions options;
  ErosionWalls walls;
  std::optional<EngineState> state;
  std::size_t cumulative = 0;
  Projectiles projectiles;  // of the barrage in progress
  ErosionRunInput input;
  StoppingRule rule;
  ExperimentResult out;
};

Series start_series(const Sweep& sweep, const SweepRun& run) {
  const Material& mat = sweep.variants[run.variant].material;
  Series s;
  s.run = &run;
  s.cake = sweep.protocol != ErosionProtocol::aggregate;
  s.out.before = sweep_target_sample(sweep, run);
  s.body = TargetBody{s.out.before.position_m, s.out.before.floor_y_m};
  if (s.cake && !s.body.floor_y_m)
    throw std::runtime_error(fmt::format("target '{}' is not a cake (it has no floor)", sweep.targets[run.target].name));
  s.options = sweep.placement;
  s.options.speed_m_s = run.speed_m_s;
  s.options.size = run.projectile_size;
  s.options.count = sweep.projectiles;
  s.walls = erosion_walls(s.body, mat, s.options);  // kept for the whole series: the cake only shrinks
  return s;
}

// The input of barrage b: fresh projectiles at the body as it is now.
void prepare_barrage(const Sweep& sweep, Series& s, int b) {
  const SweepVariant& variant = sweep.variants[s.run->variant];
  s.options.seed = s.run->projectile_seed + static_cast<std::uint64_t>(b - 1);
  s.projectiles = place_projectiles(s.body, variant.material, s.options);
  ErosionRunInput& in = s.input;
  in = ErosionRunInput();
  in.config = {variant.material, variant.effects, sweep.dt_s, 12, s.walls.walls, {}};
  in.holding_walls = s.walls.holding_walls;
  in.cake = s.cake;
  in.n_target = s.body.position_m.size();
  in.speed_m_s = s.run->speed_m_s;
  in.size_threshold = sweep.size_threshold;
  for (std::size_t first : s.projectiles.first) in.projectile_first.push_back(in.n_target + first);
  if (s.state) {
    append_projectiles(*s.state, s.projectiles.particles, s.walls.walls.size());
    in.particles = s.state->particles;
    in.state = s.state;
  } else {
    for (const Vec3& x : s.body.position_m) in.particles.add(x, Vec3::Zero());
    for (std::size_t p = 0; p < s.projectiles.particles.size(); ++p)
      in.particles.add(s.projectiles.particles.position_m[p], s.projectiles.particles.velocity_m_s[p]);
  }
  s.rule = sweep.stopping;
  if (!(s.rule.max_duration_s > 0.0)) s.rule.max_duration_s = protocol_duration_s(s.body, s.options);
}

// Books barrage b's result; the next barrage hits what is left of the body (eroded fragments and free
// projectiles removed).
void record_barrage(Series& s, int b, const ErosionRunResult& r, std::size_t launch_size,
                    const ProgressReport& progress) {
  BarrageResult row;
  row.barrage = b;
  row.n_target = s.input.n_target;
  row.projectile_monomers = s.projectiles.particles.size();
  s.cumulative += row.projectile_monomers;
  row.cumulative_projectile_monomers = s.cumulative;
  row.count = r.count;
  row.stopped_by_rule = r.stopped_by_rule;
  row.steps = r.steps, row.simulated_time_s = r.simulated_time_s, row.wall_time_s = r.wall_time_s;
  row.frozen_monomers = r.frozen_monomers;
  row.launch_size = launch_size;
  s.out.barrages.push_back(row);
  if (progress.line)
    progress.line(fmt::format("{} barrage {}: epsilon = {:.3f} ({}, {} steps, {:.1f} s)", s.run->id, b, r.count.epsilon,
                         r.stopped_by_rule ? "stopping rule" : "maximum duration", r.steps, r.wall_time_s));
  s.state = select_particles(r.final_state, r.in_body, s.walls.walls.size());
  s.body.position_m = s.state->particles.position_m;
  // The body after the last barrage it took (a destroyed body takes no more).
  s.out.after.kind = "eroded";
  s.out.after.position_m = r.final_state.particles.position_m;
  s.out.after.floor_y_m = s.body.floor_y_m;
  s.out.after_in_body = r.in_body;
}

}  // namespace

std::vector<ExperimentResult> run_experiments(const Sweep& sweep, const std::vector<SweepRun>& runs,
                                              const EngineFactory& make_engine, const ProgressReport& progress) {
  std::vector<Series> series;
  for (const SweepRun& run : runs) series.push_back(start_series(sweep, run));
  for (int b = 1; b <= sweep.barrages; ++b) {
    ProgressReport barrage_progress = progress;
    if (progress.clock)
      barrage_progress.clock = [&progress, b, &sweep](LaunchClock clock) {
        clock.barrage = b, clock.barrages = sweep.barrages;
        progress.clock(clock);
      };
    // A passivation series ends early when its body was eroded to nothing: no further barrage can hit it.
    std::vector<char> launched(series.size(), 0);
    for (std::size_t k = 0; k < series.size(); ++k) {
      if (series[k].body.position_m.empty()) launched[k] = 1;
      else prepare_barrage(sweep, series[k], b);
    }
    // Runs of one variant (material and effects) with the same walls share a launch.
    for (std::size_t first = 0; first < series.size(); ++first) {
      if (launched[first]) continue;
      std::vector<std::size_t> members;
      for (std::size_t k = first; k < series.size(); ++k)
        if (!launched[k] && series[k].run->variant == series[first].run->variant &&
            can_share_a_launch(series[first].input, series[k].input))
          members.push_back(k), launched[k] = 1;
      std::vector<ErosionRunInput> inputs;
      std::vector<StoppingRule> rules;
      for (std::size_t k : members) inputs.push_back(series[k].input), rules.push_back(series[k].rule);
      const std::vector<ErosionRunResult> results = run_erosion_launch(inputs, make_engine, rules, barrage_progress);
      for (std::size_t m = 0; m < members.size(); ++m)
        record_barrage(series[members[m]], b, results[m], members.size(), progress);
    }
  }
  std::vector<ExperimentResult> out;
  for (Series& s : series) out.push_back(std::move(s.out));
  return out;
}

ExperimentResult run_experiment(const Sweep& sweep, const SweepRun& run, const EngineFactory& make_engine,
                                const ProgressReport& progress) {
  return run_experiments(sweep, {run}, make_engine, progress).front();
}

std::vector<RunCost> estimate_run_costs(const Sweep& sweep, const std::vector<SweepRun>& runs, const EngineFactory& make_engine,
                                        int probe_steps) {
  struct Probe {
    Series series;
    double seconds_per_step = 0.0;
  };
  std::map<std::pair<int, int>, Probe> probes;  // by (target, variant)
  std::vector<RunCost> costs;
  for (const SweepRun& run : runs) {
    auto it = probes.find({run.target, run.variant});
    if (it == probes.end()) {
      Probe p{start_series(sweep, run)};
      prepare_barrage(sweep, p.series, 1);
      const std::unique_ptr<Engine> engine = make_engine(p.series.input.config, p.series.input.particles);
      engine->step();
      const auto started = std::chrono::steady_clock::now();
      for (int k = 0; k < probe_steps; ++k) engine->step();
      p.seconds_per_step = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() / probe_steps;
      it = probes.emplace(std::make_pair(run.target, run.variant), std::move(p)).first;
    }
    const Series& s = it->second.series;
    ProjectileOptions options = s.options;
    options.speed_m_s = run.speed_m_s, options.size = run.projectile_size;
    const double duration_s = sweep.stopping.max_duration_s > 0.0 ? sweep.stopping.max_duration_s : protocol_duration_s(s.body, options);
    RunCost cost;
    cost.max_steps = static_cast<std::int64_t>(sweep.barrages) * static_cast<std::int64_t>(std::ceil(duration_s / s.input.config.dt_s));
    cost.seconds_per_step = it->second.seconds_per_step;
    costs.push_back(cost);
  }
  return costs;
}

}  // namespace dustagg
