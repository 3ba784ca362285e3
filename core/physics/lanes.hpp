// A batch of contacts evaluated together in the lanes of a SIMD register, on host compilers only.
//
// The physics formulas are templates on their scalar: `double` for one contact (reference engine,
// Kokkos kernels on every backend) and `Lanes` for a few contacts at once (the host force kernel).
// Every lane performs exactly the operations of the scalar code in the same order, and IEEE additions,
// multiplications, divisions and square roots round the same in a lane as in a scalar register, so a
// lane's result equals the scalar one to the bit. Included by portability.hpp, which defines
// DUSTAGG_HOST_LANES where this header is usable (not under nvcc or hipcc, which compile the device
// code, and only with a standard library that has the Parallelism TS 2 <experimental/simd>).
#pragma once

#include <experimental/simd>

namespace dustagg {

namespace lanes_detail {
namespace stdx = std::experimental;
// At most four lanes: with eight (AVX-512) the batch's loads and stores outweigh the gain (measured on
// the development machine); SSE2, the x86-64 baseline, gives two.
constexpr int native_lanes = int(stdx::native_simd<double>::size());
constexpr int width = native_lanes < 4 ? native_lanes : 4;
}  // namespace lanes_detail

using Lanes = std::experimental::simd<double, std::experimental::simd_abi::deduce_t<double, lanes_detail::width>>;
using LaneMask = Lanes::mask_type;
constexpr int lane_count = int(Lanes::size());

DUSTAGG_FORMULAS_BEGIN
inline Lanes select(const LaneMask& m, const Lanes& a, const Lanes& b) {
  Lanes out = b;
  std::experimental::where(m, out) = a;
  return out;
}
inline bool any(const LaneMask& m) { return std::experimental::any_of(m); }
inline bool all(const LaneMask& m) { return std::experimental::all_of(m); }
inline LaneMask all_lanes(const Lanes&) { return LaneMask(true); }

namespace math {
inline Lanes sqrt(const Lanes& x) { return std::experimental::sqrt(x); }
inline Lanes fabs(const Lanes& x) { return std::experimental::abs(x); }
inline Lanes fmax(const Lanes& a, double b) { return select(a > b, a, Lanes(b)); }  // as math::fmax: b where a is NaN
}  // namespace math
DUSTAGG_FORMULAS_END

}  // namespace dustagg

// Eigen's matrices of lanes: a plain arithmetic scalar, mixed freely with double constants.
namespace Eigen {
template <>
struct NumTraits<dustagg::Lanes> : NumTraits<double> {
  using Real = dustagg::Lanes;
  using NonInteger = dustagg::Lanes;
  using Nested = dustagg::Lanes;
  using Literal = dustagg::Lanes;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 0, ReadCost = 1, AddCost = 1, MulCost = 1 };
};
template <class Op>
struct ScalarBinaryOpTraits<double, dustagg::Lanes, Op> {
  using ReturnType = dustagg::Lanes;
};
template <class Op>
struct ScalarBinaryOpTraits<dustagg::Lanes, double, Op> {
  using ReturnType = dustagg::Lanes;
};
}  // namespace Eigen
