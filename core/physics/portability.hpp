// Host/device portability for the physics headers.
//
// The formulas in core/physics are compiled three ways: by the reference engine (plain C++),
// inside Kokkos kernels on host spaces, and under nvcc/hipcc. These headers never include Kokkos:
// a Kokkos translation unit includes kernels/kokkos_compat.hpp first, which defines
// DUSTAGG_KOKKOS_COMPAT together with DUSTAGG_KOKKOS_FUNCTION and the dustagg::kokkos_math namespace.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#if defined(DUSTAGG_KOKKOS_COMPAT)
#define DUSTAGG_HD DUSTAGG_KOKKOS_FUNCTION
#else
#include <cmath>
#define DUSTAGG_HD inline
#endif

namespace dustagg {

using Vec3 = Eigen::Matrix<double, 3, 1>;
using Quat = Eigen::Quaternion<double>;

namespace math {
#if defined(DUSTAGG_KOKKOS_COMPAT)
using kokkos_math::sqrt;
using kokkos_math::cbrt;
using kokkos_math::pow;
using kokkos_math::fabs;
using kokkos_math::sin;
using kokkos_math::cos;
#else
using std::sqrt;
using std::cbrt;
using std::pow;
using std::fabs;
using std::sin;
using std::cos;
#endif

DUSTAGG_HD double square(double x) { return x * x; }
DUSTAGG_HD double fmax(double a, double b) { return a > b ? a : b; }
DUSTAGG_HD double fmin(double a, double b) { return a < b ? a : b; }
DUSTAGG_HD double sign(double x) { return x < 0.0 ? -1.0 : 1.0; }
DUSTAGG_HD constexpr double pi() { return 3.14159265358979323846; }
}  // namespace math

// The vector v turned by the unit quaternion q (q v q*): Eigen's own formula, written out because
// its operator* is not inlined into the force kernels.
DUSTAGG_HD Vec3 rotate(const Quat& q, const Vec3& v) {
  Vec3 twice_cross = q.vec().cross(v);
  twice_cross += twice_cross;
  return v + q.w() * twice_cross + q.vec().cross(twice_cross);
}

}  // namespace dustagg
