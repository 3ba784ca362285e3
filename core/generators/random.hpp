// Random draws that are the same on every platform: std::mt19937_64 is fully specified, but the
// standard distributions are not, so samples are drawn with these explicit transforms.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "physics/portability.hpp"

namespace dustagg {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  bool chance(double probability) { return uniform() < probability; }

  // Uniform direction on the unit sphere (Archimedes: z uniform in [-1, 1]).
  Vec3 direction() {
    const double z = 2.0 * uniform() - 1.0;
    const double phi = 2.0 * pi * uniform();
    const double s = std::sqrt(std::fmax(0.0, 1.0 - z * z));
    return Vec3(s * std::cos(phi), s * std::sin(phi), z);
  }

  // Uniform unit vector perpendicular to the unit vector d.
  Vec3 perpendicular(const Vec3& d) {
    const Vec3 helper = std::fabs(d.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 e1 = d.cross(helper).normalized();
    const Vec3 e2 = d.cross(e1);
    const double phi = 2.0 * pi * uniform();
    return std::cos(phi) * e1 + std::sin(phi) * e2;
  }

  // Uniform rotation (Shoemake's method).
  Quat rotation() {
    const double u1 = uniform(), u2 = 2.0 * pi * uniform(), u3 = 2.0 * pi * uniform();
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    return Quat(a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)).normalized();
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace dustagg
