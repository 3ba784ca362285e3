// The serial reference engine: double precision, fixed summation order, written to be obviously
// right rather than fast. Every other backend is tested against it (physics.md §5.1).
#pragma once

#include <vector>

#include "engine/engine.hpp"
#include "physics/contact_interaction.hpp"

namespace dustagg::reference {

// The history a contact carries from step to step (physics.md §3.1), with per-particle orientations:
// the contact pointers are stored in each particle's body frame.
struct Contact {
  int i, j;                   // i < j
  TangentialHistory tangential;  // body-frame pointers and twisting angle
  Vec3 normal_old;            // contact normal at the previous force evaluation
  double compression_old_m;   // delta at the previous force evaluation (at creation: at the step's start)
  bool is_new;                // created in this step, not yet evaluated
  // For the energy bookkeeping only:
  double damping_force_old_N; // normal damping force at the previous evaluation
  SpringEnergies springs_old; // tangential spring energies at the previous evaluation
};

class ReferenceEngine final : public Engine {
 public:
  // Every pair already touching (d < 2r) becomes a contact with zero tangential displacement and
  // delta_old = delta, so a generated or loaded sample starts without a damping kick (physics.md §10.6).
  ReferenceEngine(const EngineConfig& config, Particles initial);

  std::string name() const override { return "reference"; }
  void step() override;
  const Particles& particles() const override { return particles_; }
  std::vector<EnergyLedger> group_energies() const override;
  std::vector<ContactSnapshot> contacts() const override;
  std::size_t contact_count() const override { return contacts_.size(); }
  double max_compression_m() const override;
  double peak_compression_m() const override { return peak_compression_m_; }
  double time_s() const override { return static_cast<double>(step_count_) * config_.dt_s; }
  std::int64_t step_count() const override { return step_count_; }
  // Position, velocity, spin, orientation, new and old force and torque, old position.
  std::size_t bytes_per_particle() const override {
    return 8 * sizeof(Vec3) + sizeof(Quat) + config_.walls.size() * sizeof(WallContact);
  }
  std::size_t bytes_per_contact() const override { return sizeof(Contact) + sizeof(double); }

  EngineState state() const override;
  void restore(const EngineState& state) override;
  void remove_particles(const std::vector<char>& keep) override;

 private:
  // Rolling, sliding and twisting of one contact at the current configuration (updates its history).
  TangentialInteraction tangential(Contact& c, const Vec3& normal, double distance_m, bool first_evaluation) const;
  void update_contacts();
  void book_broken_contact(const Contact& c);
  EnergyLedger& ledger_of(int particle) { return ledgers_[group_of(config_, particle)]; }
  void compute_forces(bool first_evaluation);
  void compute_wall_forces(bool first_evaluation);
  Contact make_contact(int i, int j, double compression_old_m) const;
  void check_capacity() const;
  void check_finite() const;

  EngineConfig config_;
  ContactLaw law_;
  Monomer monomer_;
  Particles particles_;
  std::vector<Contact> contacts_;
  ContactLaw wall_law_;
  std::vector<WallContact> wall_contacts_;         // [particle * walls + wall]
  std::vector<double> compression_m_;              // per contact, at the last force evaluation
  double peak_compression_m_ = 0.0;                // the largest of them since the construction or a restore
  std::vector<Vec3> force_N_, torque_Nm_;          // at the current positions
  std::vector<Vec3> force_old_N_, torque_old_Nm_;  // at the previous positions
  std::vector<Vec3> position_old_m_;               // at the start of the step
  // Per particle group: elastic channels of the last evaluation, dissipation accumulated.
  std::vector<EnergyLedger> ledgers_;
  std::int64_t step_count_ = 0;
};

}  // namespace dustagg::reference
