#include "experiments/pair_collision.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "physics/characteristic.hpp"
#include "physics/jkr.hpp"

namespace dustagg {

void validate(const PairCollisionSetup& setup) {
  if (!std::isfinite(setup.speed_m_s) || setup.speed_m_s <= 0.0)
    throw std::invalid_argument(fmt::format("speed must be a positive, finite number of m/s, got {}", setup.speed_m_s));
  if (!std::isfinite(setup.offset) || setup.offset < 0.0 || setup.offset >= 1.0)
    throw std::invalid_argument(fmt::format("offset must lie in [0, 1) (units of 2r), got {}", setup.offset));
  if (!std::isfinite(setup.max_duration_s) || setup.max_duration_s < 0.0)
    throw std::invalid_argument(fmt::format("max duration must be >= 0 s, got {}", setup.max_duration_s));
  // The run lasts at most 2000 normal periods (about 3900 P_s): at P_s/1e4 that is 4e7 steps already, 125 times
  // finer than the finest step of the accuracy study (P_s/320); finer steps only make the loop endless.
  const CharacteristicScales scales = characteristic_scales(setup.engine.material);
  const double dt_min_s = scales.sliding_period_s / 1e4;
  if (!(setup.engine.dt_s >= dt_min_s))
    throw std::invalid_argument(fmt::format("dt must lie in [P_s/1e4, 0.05 P_s] = [{:.4g}, {:.4g}] s, got {} s", dt_min_s,
                                            scales.dt_max_s, setup.engine.dt_s));
  validate(setup.engine, 2);
  if (setup.speed_m_s > highest_resolved_speed_m_s(setup.engine)) {
    const double r = setup.engine.material.radius_m;
    throw std::invalid_argument(fmt::format("speed {} m/s closes {:.3g} m per step of {:.4g} s, more than a tenth of the radius "
                                            "({:.3g} m): at this dt the speed may be at most {:.4g} m/s (or lower --dt)",
                                            setup.speed_m_s, setup.speed_m_s * setup.engine.dt_s, setup.engine.dt_s, 0.1 * r,
                                            highest_resolved_speed_m_s(setup.engine)));
  }
}

// A step may close at most a tenth of the radius, or the contact is entered too deep to resolve.
double highest_resolved_speed_m_s(const EngineConfig& engine) { return 0.1 * engine.material.radius_m / engine.dt_s; }

double energy_residual(const PairCollisionResult& r) {
  return (r.energy.total() - r.initial_energy_J) / std::fabs(r.initial_energy_J);
}

std::vector<std::string> resolution_warnings(const PairCollisionResult& r) {
  std::vector<std::string> out;
  if (!r.stuck && r.steps_in_contact < min_steps_in_contact)
    out.push_back(fmt::format("under-resolved: {} steps in contact (fewer than {}); lower --dt", r.steps_in_contact, min_steps_in_contact));
  if (std::fabs(energy_residual(r)) > max_energy_residual)
    out.push_back(fmt::format("under-resolved: the energy balance is off by {:.3g} % of the initial energy (more than {:g} %); lower --dt",
                              100.0 * std::fabs(energy_residual(r)), 100.0 * max_energy_residual));
  return out;
}

Particles pair_collision_particles(const PairCollisionSetup& setup) {
  const double r = setup.engine.material.radius_m;
  // Start half a step's flight outside contact, so the surfaces touch in the middle of the first
  // step: the Verlet half-kick of that step then matches the work of the attraction while in contact.
  // (Touching at the start of a step would miss up to half a step of the -8/9 F_c snap-in force.)
  const double start_distance = 2.0 * r + 0.5 * setup.speed_m_s * setup.engine.dt_s;
  const double b = setup.offset * 2.0 * r;
  const Vec3 half_separation = 0.5 * Vec3(std::sqrt(start_distance * start_distance - b * b), b, 0.0);
  const Vec3 half_velocity(0.5 * setup.speed_m_s, 0.0, 0.0);
  Particles p;
  p.add(half_separation, -half_velocity);
  p.add(-half_separation, half_velocity);
  return p;
}

namespace {

// Energy of the relative normal vibration of the pair about JKR equilibrium.
double normal_vibration_energy(const Engine& engine, const ContactLaw& law, double reduced_mass_kg, double compression) {
  const Particles& p = engine.particles();
  const Vec3 normal = (p.position_m[0] - p.position_m[1]).normalized();
  const double v_normal = (p.velocity_m_s[0] - p.velocity_m_s[1]).dot(normal);
  return 0.5 * reduced_mass_kg * v_normal * v_normal + jkr_potential(law, jkr_contact_radius(law, compression)) -
         jkr_potential(law, law.a0_m);
}

}  // namespace

PairCollisionResult run_pair_collision(const PairCollisionSetup& setup, const EngineFactory& make_engine,
                                       const StepObserver& observe) {
  validate(setup);
  const CharacteristicScales scales = characteristic_scales(setup.engine.material);
  const ContactLaw law = sphere_sphere_law(setup.engine.material);
  const double reduced_mass = 0.5 * make_monomer(setup.engine.material).mass_kg;
  const double max_duration = setup.max_duration_s > 0.0 ? setup.max_duration_s : 2000.0 * scales.normal_period_s;
  const double settle_time = 10.0 * scales.normal_period_s;
  const double settle_energy = 1e-3 * scales.breaking_energy_J;

  std::unique_ptr<Engine> engine = make_engine(setup.engine, pair_collision_particles(setup));
  if (observe) observe(*engine);
  PairCollisionResult result;
  result.initial_energy_J = engine->energies().total();
  std::optional<double> contact_start_s;
  while (engine->time_s() < max_duration) {
    engine->step();
    if (observe) observe(*engine);
    const std::vector<ContactSnapshot> contacts = engine->contacts();
    if (!contacts.empty()) {
      ++result.steps_in_contact;
      if (!contact_start_s) contact_start_s = engine->time_s() - setup.engine.dt_s;
      result.peak_compression_m = std::max(result.peak_compression_m, contacts.front().compression_m);
      if (engine->time_s() - *contact_start_s >= settle_time &&
          normal_vibration_energy(*engine, law, reduced_mass, contacts.front().compression_m) < settle_energy) {
        result.settled = true;
        break;
      }
    } else if (contact_start_s) {
      result.contact_duration_s = engine->time_s() - *contact_start_s;
      break;  // separated: no force acts any more, the velocities are final
    }
  }
  const Particles& p = engine->particles();
  result.stuck = !engine->contacts().empty();
  if (!result.stuck && contact_start_s)
    result.restitution = (p.velocity_m_s[0] - p.velocity_m_s[1]).norm() / setup.speed_m_s;
  result.angular_speed_out_rad_s = {p.angular_velocity_rad_s[0].norm(), p.angular_velocity_rad_s[1].norm()};
  result.energy = engine->energies();
  result.steps = engine->step_count();
  result.duration_s = engine->time_s();
  return result;
}

StickingVelocity find_sticking_velocity(PairCollisionSetup setup, const EngineFactory& make_engine,
                                        double relative_width) {
  const auto sticks = [&](double speed) {
    setup.speed_m_s = speed;
    return run_pair_collision(setup, make_engine).stuck;
  };
  // Probe no faster than the step resolves: a strongly damped pair (large T_vis) sticks at every such speed.
  constexpr double lowest_probe_m_s = 1e-3;
  const double highest_probe_m_s = std::min(1e3, highest_resolved_speed_m_s(setup.engine));
  double lo = lowest_probe_m_s, hi = 2.0 * lowest_probe_m_s;
  if (!sticks(lo))
    throw std::runtime_error(fmt::format("the pair bounces even at {} m/s: no sticking velocity above it", lo));
  while (sticks(hi)) {
    lo = hi;
    if (hi == highest_probe_m_s)
      throw std::runtime_error(fmt::format("the pair sticks at every speed up to {:.4g} m/s, the highest this dt "
                                           "resolves (lower --dt to probe faster)", highest_probe_m_s));
    hi = std::min(2.0 * hi, highest_probe_m_s);
  }
  while (hi - lo > relative_width * hi) {
    const double mid = 0.5 * (lo + hi);
    (sticks(mid) ? lo : hi) = mid;
  }
  return {lo, hi};
}

}  // namespace dustagg
