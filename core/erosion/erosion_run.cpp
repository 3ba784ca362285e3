#include "erosion/erosion_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>

namespace dustagg {

EngineState select_particles(const EngineState& s, const std::vector<char>& keep, std::size_t walls) {
  std::vector<int> new_index(s.particles.size(), -1);
  EngineState out;
  out.step = s.step;
  out.ledger = s.ledger;
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    if (!keep[p]) continue;
    new_index[p] = static_cast<int>(out.particles.size());
    out.particles.add(s.particles.position_m[p], s.particles.velocity_m_s[p], s.particles.angular_velocity_rad_s[p]);
    out.particles.orientation.back() = s.particles.orientation[p];
    out.force_N.push_back(s.force_N[p]);
    out.torque_Nm.push_back(s.torque_Nm[p]);
    for (std::size_t w = 0; w < walls; ++w) out.wall_contacts.push_back(s.wall_contacts[p * walls + w]);
  }
  for (ContactRecord c : s.contacts) {
    if (new_index[c.i] < 0 || new_index[c.j] < 0) continue;
    c.i = new_index[c.i], c.j = new_index[c.j];
    out.contacts.push_back(c);
  }
  return out;
}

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

// The run's bookkeeping of which input particles the engine still integrates.
class ErosionDriver {
 public:
  ErosionDriver(const ErosionRunInput& in, const EngineFactory& make_engine, const StoppingRule& rule)
      : in_(in), make_engine_(make_engine), rule_(rule), walls_(in.config.walls.size()) {
    engine_ = make_engine_(in_.config, in_.particles);
    if (in_.state) engine_->restore(*in_.state);
    const std::size_t n = in_.particles.size();
    for (std::size_t p = 0; p < n; ++p) global_.push_back(p);
    initial_velocity_ = in_.particles.velocity_m_s;
    projectile_of_.assign(n, -1);
    for (std::size_t k = 0; k + 1 < in_.projectile_first.size(); ++k)
      for (std::size_t p = in_.projectile_first[k]; p < in_.projectile_first[k + 1]; ++p) projectile_of_[p] = static_cast<int>(k);
    resolved_.assign(in_.projectile_first.size() - 1, 0);
    target_extent_ = extent_of(std::vector<Vec3>(in_.particles.position_m.begin(), in_.particles.position_m.begin() + in_.n_target));
  }

  ErosionRunResult run(const ProgressReport& progress) {
    const auto started = std::chrono::steady_clock::now();
    const double dt = in_.config.dt_s;
    const std::int64_t check_steps = std::max<std::int64_t>(1, std::llround(rule_.check_every_s / dt));
    const std::int64_t first_step = engine_->step_count();
    const std::int64_t last_step = first_step + static_cast<std::int64_t>(std::ceil(rule_.max_duration_s / dt));
    double last_change_s = engine_->time_s(), last_report = 0.0;
    ErosionRunResult result;
    while (engine_->step_count() < last_step) {
      for (std::int64_t k = 0; k < check_steps && engine_->step_count() < last_step; ++k) engine_->step();
      const Check c = check();
      if (c.contacts_changed) last_change_s = engine_->time_s();
      const bool quiet = engine_->time_s() - last_change_s >= rule_.quiet_time_s;
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      if (progress && elapsed - last_report > 10.0) {
        last_report = elapsed;
        progress(fmt::format("t = {:.3g} s, {} monomers integrated, {} frozen, {} contacts, projectiles resolved {}/{}",
                             engine_->time_s(), global_.size(), frozen_count_, engine_->contact_count(), c.resolved,
                             resolved_.size()));
      }
      if (c.all_resolved && quiet && c.free_fragments == 0) {
        result.stopped_by_rule = true;
        break;
      }
    }
    result.steps = engine_->step_count() - first_step;
    result.simulated_time_s = static_cast<double>(result.steps) * dt;
    result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result.frozen_monomers = frozen_count_;
    finish(result);
    return result;
  }

 private:
  struct Check {
    bool contacts_changed = false, all_resolved = false;
    std::size_t resolved = 0, free_fragments = 0;
  };

  // The contact graph of a state's particles, with the holding walls as one node.
  ErosionGraph graph_of(const EngineState& s) const {
    ErosionGraph g;
    g.n_monomers = s.particles.size();
    g.cake = in_.cake;
    for (const ContactRecord& c : s.contacts) g.contacts.emplace_back(c.i, c.j);
    for (std::size_t p = 0; p < s.particles.size(); ++p)
      for (int w = 0; w < in_.holding_walls; ++w)
        if (s.wall_contacts[p * walls_ + w].active) {
          g.wall_held.push_back(static_cast<int>(p));
          break;
        }
    return g;
  }

  Check check() {
    const EngineState s = engine_->state();
    const double r = in_.config.material.radius_m;
    Check out;
    // Contact set, in input indices (wall contacts as negative partners).
    std::vector<std::pair<long, long>> signature;
    for (const ContactRecord& c : s.contacts) signature.emplace_back(global_[c.i], global_[c.j]);
    for (std::size_t p = 0; p < s.particles.size(); ++p)
      for (std::size_t w = 0; w < walls_; ++w)
        if (s.wall_contacts[p * walls_ + w].active) signature.emplace_back(global_[p], -1 - static_cast<long>(w));
    std::sort(signature.begin(), signature.end());
    out.contacts_changed = signature != signature_;
    signature_ = std::move(signature);

    const ErosionGraph graph = graph_of(s);
    const Components comp = connected_components(graph);
    int body = in_.cake ? comp.wall_label : 0;  // labels follow first appearance; aggregates: the largest
    if (!in_.cake)
      for (std::size_t k = 0; k < comp.size.size(); ++k)
        if (comp.size[k] > comp.size[body]) body = static_cast<int>(k);
    std::vector<Cluster> clusters(comp.size.size());
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      Cluster& c = clusters[comp.label[p]];
      c.centre += s.particles.position_m[p];
      c.velocity += s.particles.velocity_m_s[p];
      c.lowest_y_m = std::min(c.lowest_y_m, s.particles.position_m[p].y());
      c.highest_y_m = std::max(c.highest_y_m, s.particles.position_m[p].y());
      for (std::size_t w = 0; w < walls_; ++w) c.touches_wall = c.touches_wall || s.wall_contacts[p * walls_ + w].active;
    }
    for (std::size_t k = 0; k < clusters.size(); ++k) clusters[k].centre /= comp.size[k], clusters[k].velocity /= comp.size[k];
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      Cluster& c = clusters[comp.label[p]];
      c.radius_m = std::max(c.radius_m, (s.particles.position_m[p] - c.centre).norm() + r);
    }

    // Projectiles: hit once deflected or joined to anything else; missed once receding untouched.
    std::vector<char> deflected(resolved_.size(), 0);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      const int k = projectile_of_[global_[p]];
      if (k < 0 || resolved_[k]) continue;
      const Vec3& v0 = initial_velocity_[global_[p]];
      const bool turned = (s.particles.velocity_m_s[p] - v0).norm() > 1e-3 * in_.speed_m_s;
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
      const Vec3 x = s.particles.position_m[local - global_.begin()] - target_extent_.centre_m;
      const Vec3 v = s.particles.velocity_m_s[local - global_.begin()];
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
    std::vector<char> keep(s.particles.size(), 1);
    std::size_t freezing = 0;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
      if (gone[comp.label[p]]) keep[p] = 0, ++freezing;
    for (std::size_t k = 0; k < clusters.size(); ++k) out.free_fragments += static_cast<int>(k) != body && !gone[k];
    if (freezing > 0) freeze(s, keep);
    return out;
  }

  // Takes the particles not kept out of the engine; they fly on ballistically and keep their contacts.
  void freeze(const EngineState& s, const std::vector<char>& keep) {
    std::vector<int> frozen_index(s.particles.size(), -1);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      if (keep[p]) continue;
      const std::size_t g = global_[p];
      ++frozen_count_;
      frozen_index[p] = static_cast<int>(g);
      FrozenMonomer f{g, s.particles.position_m[p], s.particles.velocity_m_s[p], s.particles.angular_velocity_rad_s[p],
                      s.particles.orientation[p], engine_->time_s()};
      frozen_monomers_.push_back(f);
    }
    for (const ContactRecord& c : s.contacts)
      if (!keep[c.i] && !keep[c.j]) frozen_contacts_.emplace_back(frozen_index[c.i], frozen_index[c.j]);
    EngineState kept = select_particles(s, keep, walls_);
    std::vector<std::size_t> global;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
      if (keep[p]) global.push_back(global_[p]);
    global_ = std::move(global);
    engine_ = make_engine_(in_.config, kept.particles);
    engine_->restore(kept);
  }

  void finish(ErosionRunResult& result) const {
    const EngineState s = engine_->state();
    const std::size_t n = in_.particles.size();
    EngineState& out = result.final_state;
    out.step = s.step;
    out.ledger = s.ledger;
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
      out.particles.position_m[f.global] = f.position + f.velocity * (engine_->time_s() - f.frozen_at_s);
      out.particles.velocity_m_s[f.global] = f.velocity;
      out.particles.angular_velocity_rad_s[f.global] = f.spin;
      out.particles.orientation[f.global] = f.orientation;  // (its rotation is of no consequence)
    }
    for (ContactRecord c : s.contacts) {
      c.i = static_cast<int>(global_[c.i]), c.j = static_cast<int>(global_[c.j]);
      if (c.i > c.j) std::swap(c.i, c.j);
      out.contacts.push_back(c);
    }
    ErosionGraph g = graph_of(out);  // frozen fragments keep their internal contacts
    g.n_target = in_.n_target;
    g.contacts.insert(g.contacts.end(), frozen_contacts_.begin(), frozen_contacts_.end());
    result.count = count_erosion(g, in_.size_threshold, &result.in_body);
  }

  struct FrozenMonomer {
    std::size_t global;
    Vec3 position, velocity, spin;
    Quat orientation;
    double frozen_at_s;
  };

  const ErosionRunInput& in_;
  const EngineFactory& make_engine_;
  StoppingRule rule_;
  std::size_t walls_;
  std::unique_ptr<Engine> engine_;
  std::vector<std::size_t> global_;  // input index of each integrated particle
  std::size_t frozen_count_ = 0;
  std::vector<FrozenMonomer> frozen_monomers_;
  std::vector<std::pair<int, int>> frozen_contacts_;
  std::vector<Vec3> initial_velocity_;
  std::vector<int> projectile_of_;
  std::vector<char> resolved_;
  Extent target_extent_;
  std::vector<std::pair<long, long>> signature_;
};

}  // namespace

ErosionRunResult run_erosion(const ErosionRunInput& input, const EngineFactory& make_engine, const StoppingRule& rule,
                             const ProgressReport& progress) {
  if (input.projectile_first.size() < 2) throw std::invalid_argument("an erosion run needs at least one projectile");
  ErosionDriver driver(input, make_engine, rule);
  return driver.run(progress);
}

}  // namespace dustagg
