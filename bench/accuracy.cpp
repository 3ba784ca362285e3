// What accuracy costs in time (docs/accuracy.md): for the observables users care about, every knob
// that trades accuracy for time, each point as (error against a converged reference, cost).
//
//   dustagg_bench_accuracy [--output DIR] [--quick]
//
// Observables: restitution of head-on monomer pairs at 1, 10 and 60 m/s; the pair sticking velocity;
// the energy-balance residual of two colliding BAM2 aggregates; epsilon of a small cake bombardment
// (mean and seed scatter). Knobs: dt from P_s/10 to P_s/320; Newton iterations of the JKR contact
// radius; the contact-radius solver itself (Newton, fixed steps, a tabulated inverse, float); the
// Verlet skin; the effect sets. Cost: time per step of the full model on a 1e4-monomer BAM2 aggregate
// (the fastest backend of the build), times the steps one simulated microsecond takes.
// Writes DIR/accuracy.json; `dustagg plot DIR` draws its figures (accuracy_dt, accuracy_newton, accuracy_solver).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>

#include "erosion/experiment.hpp"
#include "experiments/pair_collision.hpp"
#include "generators/generators.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "physics/characteristic.hpp"
#include "physics/jkr.hpp"
#include "reference/reference_engine.hpp"

using namespace dustagg;
using Clock = std::chrono::steady_clock;

namespace {

const Material mat = silicate();
const CharacteristicScales scales = characteristic_scales(mat);
bool quick = false;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

EngineFactory reference_factory() {
  return [](const EngineConfig& c, Particles p) -> std::unique_ptr<Engine> {
    return std::make_unique<reference::ReferenceEngine>(c, std::move(p));
  };
}
std::string fastest_backend() { return kokkos_backends().back(); }
EngineFactory fast_factory() {
  const std::string name = fastest_backend();
  return [name](const EngineConfig& c, Particles p) { return make_kokkos_engine(name, c, p); };
}

EngineConfig config(double dt_fraction, Effects fx = {}, Numerics numerics = {}) {
  numerics.allow_dt_above_limit = true;  // P_s/10 lies beyond the 0.05 P_s that runs accept: shown, not used
  EngineConfig c{mat, fx, scales.sliding_period_s / dt_fraction, 12, {}, numerics};
  return c;
}

Sample generated(const std::string& kind, std::int64_t n, std::uint64_t seed, double base_um = 0.0) {
  GeneratorOptions g;
  g.kind = kind;
  g.n = n;
  g.seed = seed;
  if (base_um > 0) g.base_x_m = g.base_z_m = base_um * 1e-6;
  return generate(g, mat);
}

// Seconds per step of `config` on a static 1e4-monomer BAM2 aggregate (the cost yardstick).
double step_time_s(const EngineConfig& c) {
  static const Sample bam2 = generated("bam2", quick ? 2000 : 10000, 3);
  Particles p;
  for (const Vec3& x : bam2.position_m) p.add(x, Vec3::Zero());
  const auto engine = fast_factory()(c, p);
  for (int k = 0; k < 3; ++k) engine->step();
  const int steps = quick ? 10 : 40;
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) engine->step();
  return seconds_since(t0) / steps;
}

std::optional<double> restitution(double speed, const EngineConfig& c) {
  PairCollisionSetup s;
  s.engine = c;
  s.speed_m_s = speed;
  return run_pair_collision(s, reference_factory()).restitution;
}

double sticking_velocity(const EngineConfig& c) {
  PairCollisionSetup s;
  s.engine = c;
  const StickingVelocity v = find_sticking_velocity(s, reference_factory(), 1e-3);
  return 0.5 * (v.highest_sticking_m_s + v.lowest_bouncing_m_s);
}

// Largest |E(t) - E0| / E_kin(0) while two 300-monomer BAM2 aggregates collide head-on at 1 m/s for 1 us.
double aggregate_energy_residual(const EngineConfig& c) {
  const Sample a = generated("bam2", quick ? 100 : 300, 7), b = generated("bam2", quick ? 100 : 300, 8);
  const Extent ea = extent_of(a.position_m), eb = extent_of(b.position_m);
  // b sits on the +x side, shifted by the least distance at which no monomer pair is within 2.05 r:
  // the first contacts form at once.
  const auto closest = [&](double shift) {
    double d = 1e300;
    for (const Vec3& x : a.position_m)
      for (const Vec3& y : b.position_m) d = std::min(d, (y - eb.centre_m + Vec3(shift, 0, 0) - (x - ea.centre_m)).norm());
    return d;
  };
  double near = 0.0, far = ea.outer_radius_m + eb.outer_radius_m + 2.05 * mat.radius_m;
  for (int k = 0; k < 40; ++k) (closest(0.5 * (near + far)) > 2.05 * mat.radius_m ? far : near) = 0.5 * (near + far);
  Particles p;
  for (const Vec3& x : a.position_m) p.add(x - ea.centre_m, Vec3(0.5, 0, 0));
  for (const Vec3& x : b.position_m) p.add(x - eb.centre_m + Vec3(far, 0, 0), Vec3(-0.5, 0, 0));
  const auto engine = fast_factory()(c, p);
  const EnergyLedger start = engine->energies();
  const double e0 = start.total(), scale = start.kinetic();
  double worst = 0.0;
  const std::int64_t steps = std::llround((quick ? 0.3e-6 : 1e-6) / c.dt_s);
  for (std::int64_t k = 0; k < steps; ++k) {
    engine->step();
    if (k % 20 == 0) worst = std::max(worst, std::fabs(engine->energies().total() - e0) / scale);
  }
  return worst;
}

// Epsilon of a 1500-monomer cake hit by 3 monomers at 15 m/s for 2 us, per seed.
std::vector<double> cake_epsilon(const EngineConfig& c) {
  Sweep s;
  s.name = "accuracy";
  s.protocol = ErosionProtocol::cake_normal;
  GeneratorOptions g;
  g.kind = "rbd";
  g.n = quick ? 500 : 1500;
  g.base_x_m = g.base_z_m = quick ? 9e-6 : 15e-6;
  s.targets = {{"cake", {"", g}, 0.0}};
  s.variants = {{"variant", c.effects, c.material}};
  s.velocities_m_s = {15.0};
  s.projectile_sizes = {1};
  s.seeds = quick ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 3, 4};
  s.projectiles = 3;
  s.placement.protocol = s.protocol;
  s.placement.edge_margin_m = 2e-6;
  s.placement.injection_m = 1e-6;
  s.stopping.max_duration_s = quick ? 0.5e-6 : 2e-6;
  s.stopping.quiet_time_s = 1.0;  // fixed duration: the same physical time at every knob setting
  s.dt_s = c.dt_s;
  const EngineConfig base = c;
  const EngineFactory make = [base](const EngineConfig& run_config, Particles p) {
    EngineConfig with_numerics = run_config;
    with_numerics.numerics = base.numerics;
    return fast_factory()(with_numerics, std::move(p));
  };
  std::vector<double> out;
  for (const SweepRun& run : sweep_runs(s)) out.push_back(run_experiment(s, run, make).barrages.front().count.epsilon);
  return out;
}

struct MeanSpread {
  double mean = 0, spread = 0;  // spread: sample standard deviation
};
MeanSpread mean_spread(const std::vector<double>& v) {
  MeanSpread m;
  for (double x : v) m.mean += x / v.size();
  for (double x : v) m.spread += (x - m.mean) * (x - m.mean) / std::max<std::size_t>(1, v.size() - 1);
  m.spread = std::sqrt(m.spread);
  return m;
}

double relative_error(std::optional<double> value, std::optional<double> reference) {
  if (!value || !reference) return std::nan("");
  return std::fabs(*value - *reference) / std::fabs(*reference);
}

// ---- the observables against dt and Newton iterations ------------------------------------------
struct Observables {
  std::optional<double> e1, e10, e60;
  double sticking = 0, residual = 0;
  MeanSpread epsilon;
};
// An observable the integration cannot deliver (a NaN, a capacity overflow from overlapping grains)
// is reported as NaN: the knob setting is unstable there.
template <class F>
auto or_nan(F f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::exception& e) {
    fmt::print("  (unstable: {})\n", e.what());
    return decltype(f())();
  }
}
Observables observe(const EngineConfig& c) {
  Observables o;
  o.e1 = or_nan([&] { return restitution(1.0, c); });
  o.e10 = or_nan([&] { return restitution(10.0, c); });
  o.e60 = or_nan([&] { return restitution(60.0, c); });
  o.sticking = or_nan([&] { return std::optional<double>(sticking_velocity(c)); }).value_or(std::nan(""));
  o.residual = or_nan([&] { return std::optional<double>(aggregate_energy_residual(c)); }).value_or(std::nan(""));
  o.epsilon = or_nan([&] { return std::optional<MeanSpread>(mean_spread(cake_epsilon(c))); }).value_or(MeanSpread{std::nan(""), std::nan("")});
  return o;
}

nlohmann::json knob_point(const std::string& knob, const std::string& value, const Observables& o, const Observables& ref,
                          double cost, bool is_default) {
  return {{"knob", knob},
          {"value", value},
          {"default", is_default},
          {"restitution_1", o.e1.value_or(std::nan(""))},
          {"restitution_10", o.e10.value_or(std::nan(""))},
          {"restitution_60", o.e60.value_or(std::nan(""))},
          {"error_restitution_1", relative_error(o.e1, ref.e1)},
          {"error_restitution_10", relative_error(o.e10, ref.e10)},
          {"error_restitution_60", relative_error(o.e60, ref.e60)},
          {"sticking_velocity_m_s", o.sticking},
          {"error_sticking_velocity", relative_error(o.sticking, ref.sticking)},
          {"energy_residual", o.residual},
          {"epsilon_mean", o.epsilon.mean},
          {"epsilon_seed_spread", o.epsilon.spread},
          {"error_epsilon", std::fabs(o.epsilon.mean - ref.epsilon.mean)},
          {"cost_s_per_simulated_us", cost}};
}

void print_point(const nlohmann::json& p) {
  fmt::print("{:>8} {:>10} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>7.2f}+-{:<5.2f} {:>9.3g} {}\n",
             p["knob"].get<std::string>(), p["value"].get<std::string>(), p["error_restitution_1"].get<double>(),
             p["error_restitution_10"].get<double>(), p["error_restitution_60"].get<double>(),
             p["error_sticking_velocity"].get<double>(), p["energy_residual"].get<double>(), p["epsilon_mean"].get<double>(),
             p["epsilon_seed_spread"].get<double>(), p["cost_s_per_simulated_us"].get<double>(),
             p["default"].get<bool>() ? "(default)" : "");
}

// ---- the contact-radius solver on its own ---------------------------------------------------------
// A tabulated inverse: a on N equal steps of s = sqrt(delta + delta_c) (a is smooth in s, not in
// delta, at breaking), linear in between.
struct TabulatedRadius {
  double delta_c, step;
  std::vector<double> a;
  TabulatedRadius(const ContactLaw& law, int n, double delta_max)
      : delta_c(law.delta_c_m), step(std::sqrt(delta_max + law.delta_c_m) / (n - 1)) {
    for (int k = 0; k < n; ++k) a.push_back(jkr_contact_radius(law, k * step * k * step - delta_c));
  }
  double operator()(double delta) const {
    const double u = std::min(std::sqrt(std::max(delta + delta_c, 0.0)) / step, static_cast<double>(a.size() - 1) - 1e-9);
    const std::size_t k = static_cast<std::size_t>(u);
    return a[k] + (u - k) * (a[k + 1] - a[k]);
  }
};

// The same Newton iteration in single precision (what a float kernel would get).
float contact_radius_float(const ContactLaw& law, float delta) {
  const float d = std::fmax(delta, static_cast<float>(-law.delta_c_m));
  const float a0_32 = static_cast<float>(law.a0_m * std::sqrt(law.a0_m)), r_delta = static_cast<float>(law.reduced_radius_m) * d;
  float x = std::sqrt(static_cast<float>(law.a_break_m) + static_cast<float>(law.newton_start_c2) * std::sqrt(d + static_cast<float>(law.delta_c_m)));
  for (int it = 0; it < 8; ++it) {
    const float x3 = x * x * x, slope = 4.0f * x3 - (2.0f / 3.0f) * a0_32;
    if (!(slope > 1e-6f * x3)) break;
    x = (3.0f * x3 * x + r_delta) / slope;
  }
  return x * x;
}

struct SolverPoint {
  std::string name;
  double max_error, ns_per_solve;
};

// Max relative error of a(delta) against jkr_compression's exact inverse and the time per solve, over
// compressions from breaking to 5 delta0 (what collisions up to ~60 m/s reach).
template <class Solve>
SolverPoint time_solver(const std::string& name, const ContactLaw& law, Solve solve) {
  const int n = quick ? 20000 : 200000;
  const double lo = -law.delta_c_m, hi = 5.0 * law.delta0_m;
  double worst = 0.0;
  for (int k = 0; k <= 2000; ++k) {
    const double a_exact = law.a_break_m + (2.2 * law.a0_m - law.a_break_m) * k / 2000.0;  // a -> delta is exact
    const double delta = jkr_compression(law, a_exact);
    if (delta < lo || delta > hi) continue;
    worst = std::max(worst, std::fabs(static_cast<double>(solve(delta)) - a_exact) / a_exact);
  }
  volatile double sink = 0.0;
  const auto t0 = Clock::now();
  for (int k = 0; k < n; ++k) sink = sink + static_cast<double>(solve(lo + (hi - lo) * ((k * 7919) % n) / n));
  return {name, worst, 1e9 * seconds_since(t0) / n};
}

}  // namespace

int main(int argc, char** argv) {
  dustagg::KokkosSession kokkos;  // Kokkos starts with the first Kokkos engine
  std::filesystem::path dir = ".";
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    if (arg == "--quick") quick = true;
    else if (arg == "--output" && k + 1 < argc) dir = argv[++k];
    else {
      fmt::print(stderr, "usage: dustagg_bench_accuracy [--output DIR] [--quick]\n");
      return 2;
    }
  }
  std::filesystem::create_directories(dir);
  const auto started = Clock::now();
  nlohmann::json out{{"benchmark", "accuracy"}, {"cost_backend", fastest_backend()}, {"precision", "double"}, {"quick", quick}};

  // 1. dt, against P_s/640.
  const std::vector<double> fractions = quick ? std::vector<double>{10, 40, 160} : std::vector<double>{10, 20, 40, 80, 160, 320};
  const double reference_fraction = quick ? 320 : 640;
  fmt::print("reference: dt = P_s/{:g}\n", reference_fraction);
  const Observables ref = observe(config(reference_fraction));
  const double default_fraction = scales.sliding_period_s / scales.dt_default_s;
  const double step_full = step_time_s(config(default_fraction));
  fmt::print("{:>8} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>13} {:>9}\n", "knob", "value", "err e(1)", "err e(10)", "err e(60)",
             "err v_st", "E resid", "eps +- seed", "s/us");
  out["points"] = nlohmann::json::array();
  for (double f : fractions) {
    const Observables o = observe(config(f));
    const double cost = step_full * 1e-6 / (scales.sliding_period_s / f);
    const nlohmann::json p = knob_point("dt", fmt::format("P_s/{:g}", f), o, ref, cost, std::fabs(f - default_fraction) < 1e-6);
    print_point(p);
    out["points"].push_back(p);
  }
  // 2. Newton iterations at the default dt, against the converged solve at the default dt.
  const Observables converged = observe(config(default_fraction));
  for (int iterations : {1, 2, 3, 0}) {
    Numerics numerics;
    numerics.jkr_newton_iterations = iterations;
    const EngineConfig c = config(default_fraction, {}, numerics);
    const Observables o = iterations == 0 ? converged : observe(c);
    const double cost = step_time_s(c) * 1e-6 / c.dt_s;
    const nlohmann::json p = knob_point("newton", iterations == 0 ? "converged" : std::to_string(iterations), o, converged, cost, iterations == 0);
    print_point(p);
    out["points"].push_back(p);
  }
  // 3. Effect sets: model choices, not approximations; their cost and what they change in epsilon.
  out["effect_sets"] = nlohmann::json::array();
  fmt::print("\n{:<34} {:>12} {:>16}\n", "effect set", "ms/step", "eps +- seed");
  const std::vector<std::pair<std::string, Effects>> sets{
      {"full, viscoelastic (default)", {DampingModel::viscoelastic, true, true, true}},
      {"full, constant damping", {DampingModel::constant, true, true, true}},
      {"full, undamped", {DampingModel::none, true, true, true}},
      {"normal only, viscoelastic", {DampingModel::viscoelastic, false, false, false}},
      {"normal only, undamped", {DampingModel::none, false, false, false}}};
  for (const auto& [name, fx] : sets) {
    const EngineConfig c = config(default_fraction, fx);
    const double t = step_time_s(c);
    const MeanSpread eps = mean_spread(cake_epsilon(c));
    fmt::print("{:<34} {:>12.3f} {:>8.2f} +- {:<5.2f}\n", name, 1e3 * t, eps.mean, eps.spread);
    out["effect_sets"].push_back({{"set", name}, {"ms_per_step", 1e3 * t}, {"epsilon_mean", eps.mean}, {"epsilon_seed_spread", eps.spread}});
  }
  // 4. Verlet skin: exact at any width (the test suite checks it); only the time changes.
  out["skin"] = nlohmann::json::array();
  fmt::print("\n{:>12} {:>12}   (a bombarded cake: particles move, so the search reruns)\n", "skin (r)", "ms/step");
  {
    const Sample cake = generated("rbd", quick ? 1000 : 5000, 2, quick ? 12 : 25);
    Particles p;
    for (const Vec3& x : cake.position_m) p.add(x, Vec3::Zero());
    double top = 0.0;
    for (const Vec3& x : cake.position_m) top = std::max(top, x.y());
    // 200 monomers at 15 m/s starting 2 to 16 um above the surface: they hit within the measurement.
    for (int k = 0; k < 200; ++k)
      p.add(Vec3(1e-6 + k % 20 * 1.1e-6, top + 2e-6 + k / 20 * 1.5e-6, 5e-6 + (k % 7) * 2e-6), Vec3(0, -15, 0));
    for (double skin : {0.0, 0.05, 0.1, 0.2, 0.3, 0.4}) {
      Numerics numerics;
      numerics.skin_radii = skin;
      const auto engine = fast_factory()(config(default_fraction, {}, numerics), p);
      for (int k = 0; k < 20; ++k) engine->step();  // past the first search
      const int steps = quick ? 50 : 1500;
      const auto t0 = Clock::now();
      for (int k = 0; k < steps; ++k) engine->step();
      const double ms = 1e3 * seconds_since(t0) / steps;
      fmt::print("{:>12.2f} {:>12.3f}{}\n", skin, ms, skin == Numerics().skin_radii ? "   (default)" : "");
      out["skin"].push_back({{"skin_radii", skin}, {"ms_per_step", ms}, {"default", skin == Numerics().skin_radii}});
    }
  }
  // 5. The contact-radius solver alone.
  const ContactLaw law = sphere_sphere_law(mat);
  std::vector<SolverPoint> solvers;
  solvers.push_back(time_solver("newton converged (default)", law, [&](double d) { return jkr_contact_radius(law, d); }));
  for (int iterations : {1, 2, 3, 4}) {
    ContactLaw fixed = law;
    fixed.newton_iterations = iterations;
    solvers.push_back(time_solver(fmt::format("newton x{}", iterations), law, [fixed](double d) { return jkr_contact_radius(fixed, d); }));
  }
  for (int n : {64, 256, 1024, 4096}) {
    const TabulatedRadius table(law, n, 5.0 * law.delta0_m);
    solvers.push_back(time_solver(fmt::format("table N={}", n), law, [&table](double d) { return table(d); }));
  }
  solvers.push_back(time_solver("newton in float", law, [&](double d) { return contact_radius_float(law, static_cast<float>(d)); }));
  fmt::print("\n{:<28} {:>14} {:>10}\n", "contact-radius solver", "max rel error", "ns/solve");
  out["solvers"] = nlohmann::json::array();
  for (const SolverPoint& s : solvers) {
    fmt::print("{:<28} {:>14.2e} {:>10.1f}\n", s.name, s.max_error, s.ns_per_solve);
    out["solvers"].push_back({{"solver", s.name}, {"max_relative_error", s.max_error}, {"ns_per_solve", s.ns_per_solve}});
  }

  out["wall_time_s"] = seconds_since(started);
  std::ofstream(dir / "accuracy.json") << out.dump(2) << "\n";
  fmt::print("\n{:.0f} s; accuracy.json in {} (figures: dustagg plot {})\n", seconds_since(started), dir.string(), dir.string());
  return 0;
}
