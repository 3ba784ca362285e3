// Host/device portability for the physics headers.
//
// The formulas in core/physics are compiled three ways: by the reference engine (plain C++),
// inside Kokkos kernels on host spaces, and under nvcc/hipcc. These headers never include Kokkos:
// a Kokkos translation unit includes kernels/kokkos_compat.hpp first, which defines
// DUSTAGG_KOKKOS_COMPAT together with DUSTAGG_KOKKOS_FUNCTION and the dustagg::kokkos_math namespace.
// The contact formulas are templates on their scalar, so that host kernels can also evaluate a batch of
// contacts in SIMD lanes (lanes.hpp) with the very same expressions.
//
// The two flavours are different functions: every formula sits between DUSTAGG_FORMULAS_BEGIN and
// DUSTAGG_FORMULAS_END, an inline namespace named after the flavour, so a host translation unit and a
// Kokkos one never hold two different inline definitions of one function (an ODR violation: the linker
// would keep one of them for both). The host-side helpers that call formulas (make_contact_law,
// characteristic_scales) are flavoured too. The data the formulas take and return (ContactLaw, Wall, the
// result structs) stays outside: one type for both.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

#if defined(DUSTAGG_KOKKOS_COMPAT)
#define DUSTAGG_HD DUSTAGG_KOKKOS_FUNCTION
#define DUSTAGG_FORMULAS_BEGIN inline namespace kokkos_formulas {
#else
#define DUSTAGG_HD inline
#define DUSTAGG_FORMULAS_BEGIN inline namespace host_formulas {
#endif
#define DUSTAGG_FORMULAS_END }

namespace dustagg {

// The formulas are templates on their scalar T: double, or Lanes (lanes.hpp) on host compilers.
template <class T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
using Vec3 = Vector3<double>;
using Quat = Eigen::Quaternion<double>;

inline constexpr double pi = 3.14159265358979323846;

DUSTAGG_FORMULAS_BEGIN
namespace math {
#if defined(DUSTAGG_KOKKOS_COMPAT)
using kokkos_math::sqrt;
using kokkos_math::cbrt;
using kokkos_math::pow;
using kokkos_math::fabs;
using kokkos_math::floor;
using kokkos_math::sin;
using kokkos_math::cos;
#else
using std::sqrt;
using std::cbrt;
using std::pow;
using std::fabs;
using std::floor;
using std::sin;
using std::cos;
#endif

DUSTAGG_HD double square(double x) { return x * x; }
DUSTAGG_HD double fmax(double a, double b) { return a > b ? a : b; }
DUSTAGG_HD double fmin(double a, double b) { return a < b ? a : b; }
DUSTAGG_HD constexpr double pi() { return dustagg::pi; }
}  // namespace math

// The scalar forms of the lane operations: a mask is a bool.
DUSTAGG_HD double select(bool m, double a, double b) { return m ? a : b; }
DUSTAGG_HD bool any(bool m) { return m; }
DUSTAGG_HD bool all(bool m) { return m; }
DUSTAGG_HD bool all_lanes(double) { return true; }  // a mask with every lane set

DUSTAGG_FORMULAS_END
}  // namespace dustagg

#if !defined(__CUDACC__) && !defined(__HIPCC__) && defined(__has_include)
#if __has_include(<experimental/simd>) && defined(_GLIBCXX_RELEASE) && _GLIBCXX_RELEASE >= 11
#define DUSTAGG_HOST_LANES 1
#include "lanes.hpp"
#endif
#endif

namespace dustagg {
DUSTAGG_FORMULAS_BEGIN
namespace math {
template <class T>
DUSTAGG_HD T sign(const T& x) {
  return select(x < 0.0, T(-1.0), T(1.0));
}
}  // namespace math

// Reductions written out, so that a double and a lane add the terms in the same order.
template <class A, class B>
DUSTAGG_HD typename A::Scalar dot(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return a.coeff(0) * b.coeff(0) + a.coeff(1) * b.coeff(1) + a.coeff(2) * b.coeff(2);
}
template <class A>
DUSTAGG_HD typename A::Scalar squared_norm(const Eigen::MatrixBase<A>& a) {
  return dot(a, a);
}
template <class A>
DUSTAGG_HD Vector3<typename A::Scalar> normalized(const Eigen::MatrixBase<A>& a) {
  return a / math::sqrt(squared_norm(a));
}

// The vector v turned by the unit quaternion q (q v q*): Eigen's own formula, written out because
// its operator* is not inlined into the force kernels.
template <class T>
DUSTAGG_HD Vector3<T> rotate(const Eigen::Quaternion<T>& q, const Vector3<T>& v) {
  Vector3<T> twice_cross = q.vec().cross(v);
  twice_cross += twice_cross;
  return v + q.w() * twice_cross + q.vec().cross(twice_cross);
}

DUSTAGG_FORMULAS_END
}  // namespace dustagg
