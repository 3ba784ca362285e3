#include "erosion/experiment.hpp"

#include <fmt/format.h>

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

ExperimentResult run_experiment(const Sweep& sweep, const SweepRun& run, const EngineFactory& make_engine,
                                const ProgressReport& progress) {
  const SweepVariant& variant = sweep.variants[run.variant];
  const Material& mat = variant.material;
  const bool cake = sweep.protocol != ErosionProtocol::aggregate;
  ExperimentResult out;
  out.before = sweep_target_sample(sweep, run);
  TargetBody body{out.before.position_m, out.before.floor_y_m};
  if (cake && !body.floor_y_m) throw std::runtime_error(fmt::format("target '{}' is not a cake (it has no floor)", sweep.targets[run.target].name));

  ProjectileOptions options = sweep.placement;
  options.speed_m_s = run.speed_m_s;
  options.size = run.projectile_size;
  options.count = sweep.projectiles;
  const ErosionWalls walls = erosion_walls(body, mat, options);  // kept for the whole series: the cake only shrinks
  std::optional<EngineState> state;
  std::size_t cumulative = 0;
  for (int b = 1; b <= sweep.barrages; ++b) {
    options.seed = run.projectile_seed + static_cast<std::uint64_t>(b - 1);
    const Projectiles projectiles = place_projectiles(body, mat, options);
    ErosionRunInput in;
    in.config = {mat, variant.effects, sweep.dt_s, 12, walls.walls, {}};
    in.holding_walls = walls.holding_walls;
    in.cake = cake;
    in.n_target = body.position_m.size();
    in.speed_m_s = run.speed_m_s;
    in.size_threshold = sweep.size_threshold;
    for (std::size_t first : projectiles.first) in.projectile_first.push_back(in.n_target + first);
    if (state) {
      append_projectiles(*state, projectiles.particles, walls.walls.size());
      in.particles = state->particles;
      in.state = state;
    } else {
      for (const Vec3& x : body.position_m) in.particles.add(x, Vec3::Zero());
      for (std::size_t p = 0; p < projectiles.particles.size(); ++p)
        in.particles.add(projectiles.particles.position_m[p], projectiles.particles.velocity_m_s[p]);
    }
    StoppingRule rule = sweep.stopping;
    if (!(rule.max_duration_s > 0.0)) rule.max_duration_s = protocol_duration_s(body, options);
    const ErosionRunResult r = run_erosion(in, make_engine, rule, progress);

    BarrageResult row;
    row.barrage = b;
    row.n_target = in.n_target;
    row.projectile_monomers = projectiles.particles.size();
    cumulative += row.projectile_monomers;
    row.cumulative_projectile_monomers = cumulative;
    row.count = r.count;
    row.stopped_by_rule = r.stopped_by_rule;
    row.steps = r.steps, row.simulated_time_s = r.simulated_time_s, row.wall_time_s = r.wall_time_s;
    row.frozen_monomers = r.frozen_monomers;
    out.barrages.push_back(row);
    if (progress)
      progress(fmt::format("{} barrage {}: epsilon = {:.3f} ({}, {} steps, {:.1f} s)", run.id, b, r.count.epsilon,
                           r.stopped_by_rule ? "stopping rule" : "maximum duration", r.steps, r.wall_time_s));

    // The next barrage hits what is left of the body (eroded fragments and free projectiles removed).
    state = select_particles(r.final_state, r.in_body, walls.walls.size());
    body.position_m = state->particles.position_m;
    if (b == sweep.barrages) {
      out.after.kind = "eroded";
      out.after.position_m = r.final_state.particles.position_m;
      out.after.floor_y_m = body.floor_y_m;
      out.after_in_body = r.in_body;
    }
  }
  return out;
}

}  // namespace dustagg
