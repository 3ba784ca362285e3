// Host particle state, structure of arrays: one array per quantity, indexed by particle.
#pragma once

#include <cstddef>
#include <vector>

#include "physics/portability.hpp"

namespace dustagg {

struct Particles {
  std::vector<Vec3> position_m;
  std::vector<Vec3> velocity_m_s;
  std::vector<Vec3> angular_velocity_rad_s;  // lab frame
  std::vector<Quat> orientation;             // rotates body-frame vectors into the lab frame

  std::size_t size() const { return position_m.size(); }

  void add(const Vec3& position, const Vec3& velocity, const Vec3& angular_velocity = Vec3::Zero()) {
    position_m.push_back(position);
    velocity_m_s.push_back(velocity);
    angular_velocity_rad_s.push_back(angular_velocity);
    orientation.push_back(Quat::Identity());
  }
  // Appends particle p of `other`, its spin and orientation included.
  void add_copy_of(const Particles& other, std::size_t p) {
    add(other.position_m[p], other.velocity_m_s[p], other.angular_velocity_rad_s[p]);
    orientation.back() = other.orientation[p];
  }
};

}  // namespace dustagg
