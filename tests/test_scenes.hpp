// Small scenes that several test programs run: an RBD cake, a bombarded cake and an erosion run's input.
#pragma once

#include <cstdint>

#include "erosion/erosion_run.hpp"
#include "erosion/placement.hpp"
#include "generators/sample.hpp"
#include "scene/scene.hpp"

namespace dustagg {

// A small RBD cake (about 2000 monomers) in its box of walls with 10 monomers falling on it at 15 m/s,
// placed as a scene places them (examples/cake_bombardment.toml).
Ensemble bombarded_cake(const Material& mat);

// An RBD cake of n monomers on a square base of side base_m (the generator's default seed).
Sample rbd_cake(const Material& mat, std::int64_t n, double base_m);

// A cake in its box of walls (erosion_walls, normal incidence) with one monomer falling on the target
// monomer at aim_m, from just above it.
ErosionRunInput monomer_dropped_on(const Material& mat, const TargetBody& cake, const Vec3& aim_m, double speed_m_s);

// A 200-monomer RBD cake with one monomer falling straight down onto its highest monomer.
ErosionRunInput falling_monomer(const Material& mat, double speed_m_s);

}  // namespace dustagg
