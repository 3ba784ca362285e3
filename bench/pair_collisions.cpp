// Two-monomer collisions across speeds and time steps: restitution, contact duration, energy-balance
// residual and run time per collision, against the finest dt as the converged reference.
// Prints a table and writes JSON (argv[1], default pair_collisions.json).
#include <chrono>
#include <cmath>
#include <fstream>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "experiments/pair_collision.hpp"
#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"

using namespace dustagg;

int main(int argc, char** argv) {
  const std::string json_path = argc > 1 ? argv[1] : "pair_collisions.json";
  const EngineFactory factory = [](const EngineConfig& c, Particles p) -> std::unique_ptr<Engine> {
    return std::make_unique<reference::ReferenceEngine>(c, std::move(p));
  };
  const CharacteristicScales scales = characteristic_scales(silicate());
  const std::vector<double> dts{1e-11, 2.5e-11, 5e-11, 1e-10, scales.dt_default_s, scales.dt_max_s};
  const std::vector<double> speeds{1, 3, 5, 10, 20, 60};
  nlohmann::json out{{"benchmark", "pair_collisions"}, {"backend", "reference"}, {"damping", "viscoelastic"},
                     {"offset", 0.0}, {"runs", nlohmann::json::array()}, {"sticking_velocity", nlohmann::json::array()}};

  fmt::print("{:>10} {:>7} {:>12} {:>14} {:>14} {:>10}\n", "dt_s", "v_m_s", "restitution", "contact_s",
             "energy_resid", "wall_ms");
  for (double dt : dts)
    for (double v : speeds) {
      PairCollisionSetup s;
      s.engine.material = silicate();
      s.engine.dt_s = dt;
      s.speed_m_s = v;
      const auto start = std::chrono::steady_clock::now();
      const PairCollisionResult r = run_pair_collision(s, factory);
      const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      const double residual = energy_residual(r);
      fmt::print("{:10.4g} {:7.3g} {:12.6f} {:14.6g} {:14.3e} {:10.3f}\n", dt, v, r.restitution.value_or(0.0),
                 r.contact_duration_s.value_or(0.0), residual, wall_ms);
      out["runs"].push_back({{"dt_s", dt}, {"speed_m_s", v}, {"outcome", r.stuck ? "stick" : "bounce"},
                             {"restitution", r.restitution.value_or(0.0)},
                             {"contact_duration_s", r.contact_duration_s.value_or(0.0)},
                             {"peak_compression_m", r.peak_compression_m}, {"energy_residual", residual},
                             {"steps", r.steps}, {"wall_ms", wall_ms}});
    }
  fmt::print("\n{:>10} {:>14} {:>18}\n", "dt_s", "damping", "sticking_v_m_s");
  for (DampingModel damping : {DampingModel::viscoelastic, DampingModel::none})
    for (double dt : dts) {
      PairCollisionSetup s;
      s.engine.material = silicate();
      s.engine.effects.damping = damping;
      s.engine.dt_s = dt;
      const StickingVelocity v = find_sticking_velocity(s, factory);
      const char* name = damping == DampingModel::none ? "none" : "viscoelastic";
      fmt::print("{:10.4g} {:>14} {:18.6f}\n", dt, name, v.highest_sticking_m_s);
      out["sticking_velocity"].push_back({{"dt_s", dt}, {"damping", name}, {"sticking_velocity_m_s", v.highest_sticking_m_s},
                                          {"bracket_m_s", {v.highest_sticking_m_s, v.lowest_bouncing_m_s}}});
    }
  std::ofstream(json_path) << out.dump(2) << "\n";
  fmt::print("\nwrote {}\n", json_path);
}
