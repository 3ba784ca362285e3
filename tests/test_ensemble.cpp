// Ensemble members advance together in one engine without interacting: member 0 of an ensemble
// follows the lone run of the same scene bit for bit, and no contact joins two members.
#include <gtest/gtest.h>

#include <algorithm>

#include "physics/characteristic.hpp"
#include "reference/reference_engine.hpp"
#include "scene/scene.hpp"

namespace dustagg {
namespace {

// An ensemble of `members` RBD cakes of n monomers on a square base of side base_m.
Scene rbd_cake_scene(int n, double base_m, int members, std::uint64_t seed) {
  Scene scene;
  scene.material = silicate();
  GeneratorOptions o;
  o.kind = "rbd";
  o.n = n;
  o.base_x_m = o.base_z_m = base_m;
  o.seed = seed;
  scene.generator = o;
  scene.members = members;
  return scene;
}

TEST(Ensemble, MembersDoNotInteractAndMemberZeroIsTheLoneRun) {
  Scene scene = rbd_cake_scene(600, 10e-6, 3, 5);
  scene.projectiles = {4, 15.0, 0.0, 0.3e-6};
  const Ensemble ensemble = build_ensemble(scene);
  ASSERT_EQ(ensemble.first.size(), 4u);
  const Particles lone = build_member(scene, 0);
  ASSERT_EQ(ensemble.first[1], lone.size());
  EXPECT_NE(build_member(scene, 1).position_m, lone.position_m);  // members differ (their seeds do)

  const EngineConfig config{scene.material, {}, characteristic_scales(scene.material).dt_default_s, 12, {}, {}};
  reference::ReferenceEngine together(config, ensemble.particles), alone(config, lone);
  for (int k = 0; k < 400; ++k) together.step(), alone.step();
  for (std::size_t i = 0; i < lone.size(); ++i) ASSERT_EQ(together.particles().position_m[i], alone.particles().position_m[i]) << i;
  const auto member_of = [&](int i) {
    return std::upper_bound(ensemble.first.begin(), ensemble.first.end(), static_cast<std::size_t>(i)) - ensemble.first.begin();
  };
  std::size_t projectile_contacts = 0;
  for (const ContactSnapshot& c : together.contacts()) {
    ASSERT_EQ(member_of(c.i), member_of(c.j)) << "contact " << c.i << "-" << c.j << " joins two members";
    const std::size_t m = member_of(c.i) - 1;
    projectile_contacts += static_cast<std::size_t>(c.j) >= ensemble.first[m + 1] - 4;
  }
  EXPECT_GT(projectile_contacts, 0u);  // the projectiles did hit
}

TEST(Ensemble, MemberGroupsKeepMembersApartEvenWhenTheyOverlap) {
  // Member 1 laid over member 0: with the groups of member_groups no contact joins them; without, the
  // engine finds the overlaps (or refuses the crowding).
  Scene scene = rbd_cake_scene(300, 8e-6, 2, 1);
  Ensemble ensemble = build_ensemble(scene);
  const Particles second = build_member(scene, 1);
  for (std::size_t i = 0; i < second.size(); ++i) ensemble.particles.position_m[ensemble.first[1] + i] = second.position_m[i];
  EngineConfig config{scene.material, {}, characteristic_scales(scene.material).dt_default_s, 12, {}, {}};
  config.particle_group = member_groups(ensemble);
  ASSERT_EQ(config.particle_group.size(), ensemble.particles.size());
  reference::ReferenceEngine grouped(config, ensemble.particles);
  for (int k = 0; k < 20; ++k) grouped.step();
  for (const ContactSnapshot& c : grouped.contacts())
    ASSERT_EQ(c.i < static_cast<int>(ensemble.first[1]), c.j < static_cast<int>(ensemble.first[1])) << "contact " << c.i << "-" << c.j;
  config.particle_group.clear();
  bool interacted = false;
  try {
    reference::ReferenceEngine mixed(config, ensemble.particles);
    for (const ContactSnapshot& c : mixed.contacts())
      interacted = interacted || (c.i < static_cast<int>(ensemble.first[1])) != (c.j < static_cast<int>(ensemble.first[1]));
  } catch (const std::exception&) {
    interacted = true;
  }
  EXPECT_TRUE(interacted);
  scene.members = 1;
  EXPECT_TRUE(member_groups(build_ensemble(scene)).empty());  // one member: one group
}

}  // namespace
}  // namespace dustagg
