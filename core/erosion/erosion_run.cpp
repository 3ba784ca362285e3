#include "erosion/erosion_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>

namespace dustagg {

namespace {

// A fragment's bounding sphere and motion.
struct Cluster {
  Vec3 centre = Vec3::Zero(), velocity = Vec3::Zero();
  double radius_m = 0.0, lowest_y_m = 1e300, highest_y_m = -1e300;
  bool touches_wall = false;
};

// Two clusters that neither touch nor approach never meet again: with no force between them their
// centre distance grows for ever.
bool receding(const Cluster& a, const Cluster& b, double gap_m) {
  const Vec3 dx = a.centre - b.centre;
  return dx.norm() > a.radius_m + b.radius_m + gap_m && dx.dot(a.velocity - b.velocity) > 0.0;
}

// One run's bookkeeping: which of its input particles are still integrated, which projectiles are
// resolved, when contacts last changed, and what has been frozen out. It sees only its own particles
// (a member of a batch sees its part of the launch's state) and never owns the engine.
class MemberRun {
 public:
  MemberRun(const ErosionRunInput& in, const StoppingRule& rule, std::int64_t start_step)
      : in_(in), rule_(rule), walls_(in.config.walls.size()), start_step_(start_step) {
    const std::size_t n = in_.particles.size();
    for (std::size_t p = 0; p < n; ++p) global_.push_back(p);
    initial_velocity_ = in_.particles.velocity_m_s;
    projectile_of_.assign(n, -1);
    for (std::size_t k = 0; k + 1 < in_.projectile_first.size(); ++k)
      for (std::size_t p = in_.projectile_first[k]; p < in_.projectile_first[k + 1]; ++p) projectile_of_[p] = static_cast<int>(k);
    resolved_.assign(in_.projectile_first.size() - 1, 0);
    target_extent_ = extent_of(std::vector<Vec3>(in_.particles.position_m.begin(), in_.particles.position_m.begin() + in_.n_target));
    const double dt = in_.config.dt_s;
    check_steps_ = std::max<std::int64_t>(1, std::llround(rule_.check_every_s / dt));
    last_step_ = start_step_ + static_cast<std::int64_t>(std::ceil(rule_.max_duration_s / dt));
    last_change_s_ = static_cast<double>(start_step_) * dt;  // the quiet time counts from the start
  }

  std::size_t integrated() const { return global_.size(); }
  bool done() const { return done_; }
  double max_duration_s() const { return rule_.max_duration_s; }
  // The next engine step (at or after `step`) at which this run is judged.
  std::int64_t next_check(std::int64_t step) const {
    const std::int64_t since = step - start_step_;
    return std::min(last_step_, start_step_ + (since / check_steps_ + 1) * check_steps_);
  }
  bool checks_at(std::int64_t step) const { return step == last_step_ || (step - start_step_) % check_steps_ == 0; }

  // Judges the run on what a check observes of its own particles at engine step `step`: finds fragments
  // that have left for good (then frozen() is true: freeze() takes them out) and ends the run when the rule
  // holds or its time is up. Returns a progress line.
  std::string judge(const Observation& o, std::int64_t step, double time_s) {
    const Check c = check(o);
    if (c.contacts_changed) last_change_s_ = time_s;
    const bool quiet = time_s - last_change_s_ >= rule_.quiet_time_s;
    stopped_by_rule_ = c.all_resolved && quiet && c.free_fragments == 0;
    done_ = stopped_by_rule_ || step >= last_step_;
    return fmt::format("{} monomers integrated, {} frozen, {} contacts, projectiles resolved {}/{}", global_.size(),
                       frozen_count_, o.contacts.size(), c.resolved, resolved_.size());
  }
  bool frozen() const { return frozen_now_; }
  // Its integrated particle p, by its input index and role.
  std::string describe(std::size_t p) const {
    const std::size_t g = global_[p];
    if (projectile_of_[g] < 0) return fmt::format("particle {} (a target monomer)", g);
    return fmt::format("particle {} (a monomer of projectile {})", g, projectile_of_[g]);
  }
  // Which of its integrated particles stay integrated after the last judgement (all, once frozen).
  std::vector<char> staying() const { return frozen_now_ ? keep_ : std::vector<char>(global_.size(), 1); }
  // Takes the fragments the last judgement found gone out of its integrated particles, as `o` (that
  // judgement's observation) shows them: they fly on ballistically and keep their contacts.
  void freeze(const Observation& o, double time_s) {
    if (!frozen_now_) return;
    frozen_now_ = false;
    std::vector<int> frozen_index(o.particles.size(), -1);
    for (std::size_t p = 0; p < o.particles.size(); ++p) {
      if (keep_[p]) continue;
      const std::size_t g = global_[p];
      ++frozen_count_;
      frozen_index[p] = static_cast<int>(g);
      frozen_monomers_.push_back({g, o.particles.position_m[p], o.particles.velocity_m_s[p], o.particles.angular_velocity_rad_s[p],
                                  o.particles.orientation[p], time_s});
    }
    for (const auto& [i, j] : o.contacts)
      if (!keep_[i] && !keep_[j]) frozen_contacts_.emplace_back(frozen_index[i], frozen_index[j]);
    std::vector<std::size_t> global;
    for (std::size_t p = 0; p < o.particles.size(); ++p)
      if (keep_[p]) global.push_back(global_[p]);
    global_ = std::move(global);
  }

  // The result, from the whole state `s` of its integrated particles at its end (after freeze()).
  ErosionRunResult finish(const EngineState& s, std::int64_t step, double time_s, double wall_time_s) const {
    ErosionRunResult result;
    result.stopped_by_rule = stopped_by_rule_;
    result.steps = step - start_step_;
    result.simulated_time_s = static_cast<double>(result.steps) * in_.config.dt_s;
    result.wall_time_s = wall_time_s;
    result.frozen_monomers = frozen_count_;
    const std::size_t n = in_.particles.size();
    EngineState& out = result.final_state;
    out.step = (in_.state ? in_.state->step : 0) + result.steps;
    out.ledgers = s.ledgers;  // the member's own
    out.particles.position_m.assign(n, Vec3::Zero());
    out.particles.velocity_m_s.assign(n, Vec3::Zero());
    out.particles.angular_velocity_rad_s.assign(n, Vec3::Zero());
    out.particles.orientation.assign(n, Quat::Identity());
    out.force_N.assign(n, Vec3::Zero());
    out.torque_Nm.assign(n, Vec3::Zero());
    out.wall_contacts.assign(n * walls_, WallContact());
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      const std::size_t g = global_[p];
      out.particles.position_m[g] = s.particles.position_m[p];
      out.particles.velocity_m_s[g] = s.particles.velocity_m_s[p];
      out.particles.angular_velocity_rad_s[g] = s.particles.angular_velocity_rad_s[p];
      out.particles.orientation[g] = s.particles.orientation[p];
      out.force_N[g] = s.force_N[p];
      out.torque_Nm[g] = s.torque_Nm[p];
      for (std::size_t w = 0; w < walls_; ++w) out.wall_contacts[g * walls_ + w] = s.wall_contacts[p * walls_ + w];
    }
    for (const FrozenMonomer& f : frozen_monomers_) {
      out.particles.position_m[f.global] = f.position + f.velocity * (time_s - f.frozen_at_s);
      out.particles.velocity_m_s[f.global] = f.velocity;
      out.particles.angular_velocity_rad_s[f.global] = f.spin;
      out.particles.orientation[f.global] = f.orientation;  // (its rotation is of no consequence)
    }
    for (ContactRecord c : s.contacts) {
      c.i = static_cast<int>(global_[c.i]), c.j = static_cast<int>(global_[c.j]);
      if (c.i > c.j) std::swap(c.i, c.j);
      out.contacts.push_back(c);
    }
    ErosionGraph g = graph_of(observation_of(out, walls_));  // frozen fragments keep their internal contacts
    g.n_target = in_.n_target;
    g.contacts.insert(g.contacts.end(), frozen_contacts_.begin(), frozen_contacts_.end());
    g.unresolved.assign(g.n_monomers, 0);
    for (std::size_t k = 0; k < resolved_.size(); ++k)
      if (!resolved_[k]) std::fill(g.unresolved.begin() + in_.projectile_first[k], g.unresolved.begin() + in_.projectile_first[k + 1], 1);
    result.count = count_erosion(g, in_.size_threshold, &result.in_body);
    return result;
  }

 private:
  struct Check {
    bool contacts_changed = false, all_resolved = false;
    std::size_t resolved = 0, free_fragments = 0;
  };

  // The contact graph of the observed particles, with the holding walls (wall 0 the floor, then the sides)
  // as one node.
  ErosionGraph graph_of(const Observation& o) const {
    ErosionGraph g;
    g.n_monomers = o.particles.size();
    g.cake = in_.cake;
    g.contacts = o.contacts;
    const int holding = (1 << in_.holding_walls) - 1;
    for (std::size_t p = 0; p < o.particles.size(); ++p)
      if (o.wall_bits[p] & 1) g.floor_held.push_back(static_cast<int>(p));
      else if (o.wall_bits[p] & holding) g.side_wall_held.push_back(static_cast<int>(p));
    return g;
  }

  Check check(const Observation& o) {
    const Particles& particles = o.particles;
    const double r = in_.config.material.radius_m;
    Check out;
    // Contact set, in input indices (wall contacts as negative partners).
    std::vector<std::pair<long, long>> signature;
    for (const auto& [i, j] : o.contacts) signature.emplace_back(global_[i], global_[j]);
    for (std::size_t p = 0; p < particles.size(); ++p)
      for (std::size_t w = 0; w < walls_; ++w)
        if ((o.wall_bits[p] >> w) & 1) signature.emplace_back(global_[p], -1 - static_cast<long>(w));
    std::sort(signature.begin(), signature.end());
    out.contacts_changed = signature != signature_;
    signature_ = std::move(signature);

    const ErosionGraph graph = graph_of(o);
    const Components comp = connected_components(graph);
    int body = in_.cake ? comp.wall_label : 0;  // labels follow first appearance; aggregates: the largest
    if (!in_.cake)
      for (std::size_t k = 0; k < comp.size.size(); ++k)
        if (comp.size[k] > comp.size[body]) body = static_cast<int>(k);
    std::vector<Cluster> clusters(comp.size.size());
    for (std::size_t p = 0; p < particles.size(); ++p) {
      Cluster& c = clusters[comp.label[p]];
      c.centre += particles.position_m[p];
      c.velocity += particles.velocity_m_s[p];
      c.lowest_y_m = std::min(c.lowest_y_m, particles.position_m[p].y());
      c.highest_y_m = std::max(c.highest_y_m, particles.position_m[p].y());
      c.touches_wall = c.touches_wall || o.wall_bits[p] != 0;
    }
    for (std::size_t k = 0; k < clusters.size(); ++k) clusters[k].centre /= comp.size[k], clusters[k].velocity /= comp.size[k];
    for (std::size_t p = 0; p < particles.size(); ++p) {
      Cluster& c = clusters[comp.label[p]];
      c.radius_m = std::max(c.radius_m, (particles.position_m[p] - c.centre).norm() + r);
    }

    // Projectiles: hit once deflected or joined to anything else; missed once receding untouched.
    std::vector<char> deflected(resolved_.size(), 0);
    for (std::size_t p = 0; p < particles.size(); ++p) {
      const int k = projectile_of_[global_[p]];
      if (k < 0 || resolved_[k]) continue;
      const Vec3& v0 = initial_velocity_[global_[p]];
      const bool turned = (particles.velocity_m_s[p] - v0).norm() > 1e-3 * in_.speed_m_s;
      const bool joined = comp.size[comp.label[p]] > in_.projectile_first[k + 1] - in_.projectile_first[k] ||
                          clusters[comp.label[p]].touches_wall;
      deflected[k] = deflected[k] || turned || joined;
    }
    for (std::size_t k = 0; k < resolved_.size(); ++k) {
      if (resolved_[k] || deflected[k]) {
        resolved_[k] = 1;
        continue;
      }
      if (in_.cake) continue;  // a projectile aimed at a cake cannot miss: the floor stops it
      const std::size_t p0 = in_.projectile_first[k];
      const auto local = std::find(global_.begin(), global_.end(), p0);
      if (local == global_.end()) continue;
      const Vec3 x = particles.position_m[local - global_.begin()] - target_extent_.centre_m;
      const Vec3 v = particles.velocity_m_s[local - global_.begin()];
      resolved_[k] = x.dot(v) > 0.0 && x.norm() > target_extent_.outer_radius_m + 4.0 * r;
    }
    out.resolved = static_cast<std::size_t>(std::count(resolved_.begin(), resolved_.end(), 1));
    out.all_resolved = out.resolved == resolved_.size();

    // Fragments that recede from the body, from every other fragment and from the holding walls.
    std::vector<char> gone(clusters.size(), 0);
    const double gap = 2.0 * r;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      if (static_cast<int>(k) == body) continue;
      const Cluster& c = clusters[k];
      bool free = !c.touches_wall && out.all_resolved;
      if (body >= 0) {
        const Cluster& b = clusters[body];
        free = free && (in_.cake ? c.lowest_y_m - r > b.highest_y_m + r + gap && c.velocity.y() > 0.0 : receding(c, b, gap));
      }
      for (std::size_t m = 0; m < clusters.size() && free; ++m)
        if (m != k && static_cast<int>(m) != body) free = receding(c, clusters[m], gap);
      for (int w = 1; w < in_.holding_walls && free; ++w) {  // side walls: would the cluster reach one below its top?
        const Wall& wall = in_.config.walls[w];
        const double approach = c.velocity.dot(wall.normal);
        if (!(approach < 0.0)) continue;
        const double t = ((c.centre - wall.point_m).dot(wall.normal) - c.radius_m) / -approach;
        free = c.lowest_y_m + c.velocity.y() * t - r > wall.top_y_m;
      }
      gone[k] = free;
    }
    keep_.assign(particles.size(), 1);
    for (std::size_t p = 0; p < particles.size(); ++p)
      if (gone[comp.label[p]]) keep_[p] = 0, frozen_now_ = true;
    for (std::size_t k = 0; k < clusters.size(); ++k) out.free_fragments += static_cast<int>(k) != body && !gone[k];
    return out;
  }

  struct FrozenMonomer {
    std::size_t global;
    Vec3 position, velocity, spin;
    Quat orientation;
    double frozen_at_s;
  };

  const ErosionRunInput& in_;
  StoppingRule rule_;
  std::size_t walls_;
  std::int64_t start_step_, check_steps_ = 1, last_step_ = 0;
  std::vector<std::size_t> global_;  // input index of each integrated particle
  std::vector<char> keep_;           // per integrated particle: not in a fragment the last judgement found gone
  bool frozen_now_ = false, done_ = false, stopped_by_rule_ = false;  // frozen_now_: some are, until freeze()
  double last_change_s_ = 0.0;
  std::size_t frozen_count_ = 0;
  std::vector<FrozenMonomer> frozen_monomers_;
  std::vector<std::pair<int, int>> frozen_contacts_;
  std::vector<Vec3> initial_velocity_;
  std::vector<int> projectile_of_;
  std::vector<char> resolved_;
  Extent target_extent_;
  std::vector<std::pair<long, long>> signature_;
};

// Appends `part` to `whole`, its particles renumbered after those already there.
void append_state(EngineState& whole, const EngineState& part, std::size_t walls) {
  const int offset = static_cast<int>(whole.particles.size());
  for (std::size_t p = 0; p < part.particles.size(); ++p) whole.particles.add_copy_of(part.particles, p);
  whole.force_N.insert(whole.force_N.end(), part.force_N.begin(), part.force_N.end());
  whole.torque_Nm.insert(whole.torque_Nm.end(), part.torque_Nm.begin(), part.torque_Nm.end());
  whole.wall_contacts.insert(whole.wall_contacts.end(), part.wall_contacts.begin(), part.wall_contacts.begin() + part.particles.size() * walls);
  for (ContactRecord c : part.contacts) {
    c.i += offset, c.j += offset;
    whole.contacts.push_back(c);
  }
}

// Several runs with the same engine settings advanced by one engine, each member in its own particle
// group (they never interact, and each follows exactly the trajectory it has alone).
class Launch {
 public:
  Launch(const std::vector<ErosionRunInput>& inputs, const EngineFactory& make_engine, const std::vector<StoppingRule>& rules)
      : inputs_(inputs), make_engine_(make_engine), walls_(inputs.front().config.walls.size()) {
    // Fresh runs start from their particles (the engine makes the touching pairs contacts, physics.md
    // §10.6); continued ones from their states. A launch holds one kind or the other.
    const bool continued = bool(inputs.front().state);
    for (const ErosionRunInput& in : inputs)
      if (bool(in.state) != continued) throw std::invalid_argument("a launch cannot mix fresh and continued runs");
    EngineState start;
    for (const ErosionRunInput& in : inputs) {
      if (continued) {
        start.step = std::max(start.step, in.state->step);
        append_state(start, *in.state, walls_);
        start.ledgers.push_back(in.state->ledgers.at(0));  // member k's ledger is group k's
      } else {
        for (std::size_t p = 0; p < in.particles.size(); ++p) start.particles.add_copy_of(in.particles, p);
      }
    }
    for (std::size_t m = 0; m < inputs.size(); ++m) members_.emplace_back(inputs[m], rules[m], start.step);
    build(start, continued);
  }

  std::vector<ErosionRunResult> run(const ProgressReport& progress) {
    const auto started = std::chrono::steady_clock::now();
    const std::int64_t first_step = engine_->step_count();
    const double start_s = engine_->time_s();
    double longest_s = 0.0;
    for (const MemberRun& m : members_) longest_s = std::max(longest_s, m.max_duration_s());
    std::vector<ErosionRunResult> results(members_.size());
    double last_report = 0.0;
    while (true) {
      std::int64_t next = std::numeric_limits<std::int64_t>::max();
      for (const MemberRun& m : members_)
        if (!m.done()) next = std::min(next, m.next_check(engine_->step_count()));
      if (next == std::numeric_limits<std::int64_t>::max()) break;
      try {
        while (engine_->step_count() < next) engine_->step();
      } catch (const NonFiniteState& e) {
        throw std::runtime_error(named(e));  // the engine's index means nothing outside the launch
      }
      const std::int64_t step = engine_->step_count();
      const double time = engine_->time_s();
      // A check reads only what it judges.
      const Observation observed = engine_->observe();
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      // Fragments found gone and members that end leave the engine (remove_particles); the whole state is
      // read only when a member ends, for its result.
      std::string line;
      std::optional<EngineState> whole;
      std::vector<char> keep;
      bool removing = false;
      std::size_t offset = 0;
      for (std::size_t k = 0; k < members_.size(); ++k) {
        MemberRun& m = members_[k];
        if (m.done()) continue;
        const std::size_t count = m.integrated();
        std::vector<char> stays(count, 1);
        if (m.checks_at(step)) {
          const Observation mine = part_of(observed, offset, count);
          line = m.judge(mine, step, time);
          stays = m.staying();
          m.freeze(mine, time);
          if (m.done()) {
            if (!whole) whole = engine_->state();
            results[k] = m.finish(part_of(*whole, k, offset, stays), step, time, elapsed);
            stays.assign(count, 0);
          }
          removing = removing || std::find(stays.begin(), stays.end(), 0) != stays.end();
        }
        keep.insert(keep.end(), stays.begin(), stays.end());
        offset += count;
      }
      if (progress.clock) {
        LaunchClock clock;
        clock.steps = step - first_step, clock.simulated_s = time - start_s, clock.max_duration_s = longest_s, clock.wall_s = elapsed;
        progress.clock(clock);
      }
      if (progress.line && elapsed - last_report > 10.0) {
        last_report = elapsed;
        progress.line(fmt::format("t = {:.3g} s, {}{}", time, line,
                             members_.size() > 1 ? fmt::format(" (last of {} members)", members_.size()) : ""));
      }
      if (removing && std::find(keep.begin(), keep.end(), 1) != keep.end()) engine_->remove_particles(keep);
    }
    return results;
  }

 private:
  // A non-finite state, with the member and the input particle it came from.
  std::string named(const NonFiniteState& e) const {
    std::size_t offset = 0;
    for (std::size_t k = 0; k < members_.size(); ++k) {
      const MemberRun& m = members_[k];
      if (m.done()) continue;
      if (e.particle < offset + m.integrated())
        return fmt::format("non-finite position or velocity at step {}: {}{}", e.step,
                           members_.size() > 1 ? fmt::format("member {} of the launch, ", k) : "", m.describe(e.particle - offset));
      offset += m.integrated();
    }
    return e.what();
  }

  // Member k's particles first + p of a launch's state for which stays[p], with their contacts,
  // renumbered, and its energy ledger (group k's).
  EngineState part_of(const EngineState& s, std::size_t k, std::size_t first, const std::vector<char>& stays) const {
    std::vector<char> mine(s.particles.size(), 0);
    std::copy(stays.begin(), stays.end(), mine.begin() + static_cast<std::ptrdiff_t>(first));
    EngineState part = select_particles(s, mine, walls_);
    part.ledgers = {s.ledgers.at(k)};  // (a launch of one member has the one group, 0)
    return part;
  }
  // The same of an observation (members never touch each other: a contact's first particle tells).
  static Observation part_of(const Observation& o, std::size_t first, std::size_t count) {
    Observation out;
    out.step = o.step;
    for (std::size_t p = first; p < first + count; ++p) out.particles.add_copy_of(o.particles, p);
    out.wall_bits.assign(o.wall_bits.begin() + first, o.wall_bits.begin() + first + count);
    const auto mine = [&](int p) { return static_cast<std::size_t>(p) >= first && static_cast<std::size_t>(p) < first + count; };
    for (const auto& [i, j] : o.contacts)
      if (mine(i)) out.contacts.emplace_back(i - static_cast<int>(first), j - static_cast<int>(first));
    return out;
  }

  void build(const EngineState& whole, bool restore) {
    EngineConfig config = inputs_.front().config;
    config.particle_group.clear();
    if (members_.size() > 1)
      for (std::size_t k = 0; k < members_.size(); ++k)
        config.particle_group.insert(config.particle_group.end(), members_[k].integrated(), static_cast<int>(k));
    try {
      engine_ = make_engine_(config, whole.particles);
    } catch (const EngineMemoryError& e) {
      if (members_.size() == 1) throw;
      throw EngineMemoryError(fmt::format("{} (this launch holds {} runs; --members-per-launch {} makes launches half as large, also with --resume once some runs have finished)", e.what(), members_.size(),
                                          std::max<std::size_t>(1, members_.size() / 2)),
                              e.bytes_asked);
    }
    if (restore) engine_->restore(whole);
  }

  const std::vector<ErosionRunInput>& inputs_;
  const EngineFactory& make_engine_;
  std::size_t walls_;
  std::vector<MemberRun> members_;
  std::unique_ptr<Engine> engine_;
};

}  // namespace

bool can_share_a_launch(const ErosionRunInput& a, const ErosionRunInput& b) {
  const auto same_wall = [](const Wall& u, const Wall& v) {
    return u.point_m == v.point_m && u.normal == v.normal && u.top_y_m == v.top_y_m;
  };
  return a.config.dt_s == b.config.dt_s && a.holding_walls == b.holding_walls && a.cake == b.cake &&
         a.config.walls.size() == b.config.walls.size() &&
         std::equal(a.config.walls.begin(), a.config.walls.end(), b.config.walls.begin(), same_wall);
}

std::vector<ErosionRunResult> run_erosion_launch(const std::vector<ErosionRunInput>& inputs, const EngineFactory& make_engine,
                                                 const std::vector<StoppingRule>& rules, const ProgressReport& progress) {
  if (inputs.empty() || rules.size() != inputs.size()) throw std::invalid_argument("a launch needs one stopping rule per run");
  for (const ErosionRunInput& in : inputs) {
    if (in.projectile_first.size() < 2) throw std::invalid_argument("an erosion run needs at least one projectile");
    if (!can_share_a_launch(inputs.front(), in)) throw std::invalid_argument("runs of one launch need the same walls and dt");
  }
  Launch launch(inputs, make_engine, rules);
  return launch.run(progress);
}

ErosionRunResult run_erosion(const ErosionRunInput& input, const EngineFactory& make_engine, const StoppingRule& rule,
                             const ProgressReport& progress) {
  return run_erosion_launch({input}, make_engine, {rule}, progress).front();
}

}  // namespace dustagg
