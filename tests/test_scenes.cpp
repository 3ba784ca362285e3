#include "test_scenes.hpp"

#include "erosion/placement.hpp"
#include "generators/generators.hpp"
#include "physics/characteristic.hpp"

namespace dustagg {

Ensemble bombarded_cake(const Material& mat) {
  Scene scene;
  scene.material = mat;
  GeneratorOptions o;
  o.kind = "rbd";
  o.n = 2000;
  o.base_x_m = o.base_z_m = 15e-6;
  o.seed = 3;
  scene.generator = o;
  scene.seed = 99;
  scene.projectiles = {10, 15.0, 0.0, 1e-6};
  return build_ensemble(scene);
}

Sample rbd_cake(const Material& mat, std::int64_t n, double base_m) {
  GeneratorOptions g;
  g.kind = "rbd";
  g.n = n;
  g.base_x_m = g.base_z_m = base_m;
  return generate(g, mat);
}

ErosionRunInput monomer_dropped_on(const Material& mat, const TargetBody& cake, const Vec3& aim_m, double speed_m_s) {
  ProjectileOptions o;
  o.protocol = ErosionProtocol::cake_normal;
  o.count = 1;
  o.speed_m_s = speed_m_s;
  o.edge_margin_m = 1e-6;
  o.injection_m = 0.05e-6;
  const Vec3 start = aim_m + Vec3(0.1 * mat.radius_m, 2.05 * mat.radius_m, 0.0);
  const ErosionWalls walls = erosion_walls(cake, mat, o);
  ErosionRunInput in;
  in.config = {mat, {}, characteristic_scales(mat).dt_default_s, 12, walls.walls, {}};
  in.holding_walls = walls.holding_walls;
  in.cake = true;
  for (const Vec3& x : cake.position_m) in.particles.add(x, Vec3::Zero());
  in.particles.add(start, Vec3(0.0, -o.speed_m_s, 0.0));
  in.n_target = cake.position_m.size();
  in.projectile_first = {in.n_target, in.n_target + 1};
  in.speed_m_s = o.speed_m_s;
  return in;
}

ErosionRunInput falling_monomer(const Material& mat, double speed_m_s) {
  const Sample s = rbd_cake(mat, 200, 6e-6);
  const TargetBody cake{s.position_m, s.floor_y_m};
  // Aimed straight down at the highest monomer (a random fall line may pass through a pore).
  Vec3 highest = cake.position_m.front();
  for (const Vec3& x : cake.position_m)
    if (x.y() > highest.y()) highest = x;
  return monomer_dropped_on(mat, cake, highest, speed_m_s);
}

}  // namespace dustagg
