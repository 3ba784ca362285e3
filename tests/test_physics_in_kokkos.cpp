// The physics headers compiled as Kokkos kernels (KOKKOS_INLINE_FUNCTION with Kokkos's math) give the
// same numbers inside a parallel_for as on the host. Host spaces are bit-identical; a GPU may contract
// multiply-adds differently, hence the relative tolerance of 1e-13 (some 100 roundings of 1e-16).
#include "kokkos_compat.hpp"

#include <gtest/gtest.h>

#include "host_flavour.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "physics/jkr.hpp"
#include "physics/tangential.hpp"

namespace dustagg {
namespace {

using SampleView = Kokkos::View<double* [3], Kokkos::DefaultExecutionSpace>;

// A free function: nvcc does not allow device lambdas inside a test body (a private member function).
void evaluate_on_device(const ContactLaw law, const double r, const int n, SampleView out) {
  Kokkos::parallel_for(
      "physics_samples", Kokkos::RangePolicy<Kokkos::DefaultExecutionSpace>(0, n), KOKKOS_LAMBDA(const int k) {
        const double delta = -law.delta_c_m + k * (0.01 * r) / n;
        const double a = jkr_contact_radius(law, delta);
        out(k, 0) = a;
        out(k, 1) = jkr_normal_force(law, a);
        const Vec3 n1 = Vec3(-1.0, 1e-4 * k / n, 0.0).normalized();
        const Vec3 n2 = Vec3(1.0, 0.0, 0.0);
        out(k, 2) = sliding_force_torques(law, r, 2 * r - delta, n1, n2, Vec3(1, 0, 0)).force_i.y();
      });
  dustagg::kokkos_compat::fence("physics_samples");
}

TEST(PhysicsInKokkos, JkrAndSlidingInAKernelMatchTheHost) {
  const ContactLaw law = sphere_sphere_law(silicate());
  const double r = silicate().radius_m;
  constexpr int n = 1000;
  SampleView out("out", n);
  evaluate_on_device(law, r, n, out);
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out);
  for (int k = 0; k < n; ++k) {
    const double delta = -law.delta_c_m + k * (0.01 * r) / n;
    const double a = jkr_contact_radius(law, delta);
    const Vec3 n1 = Vec3(-1.0, 1e-4 * k / n, 0.0).normalized();
    const double slide = sliding_force_torques(law, r, 2 * r - delta, n1, Vec3(1, 0, 0), Vec3(1, 0, 0)).force_i.y();
    EXPECT_NEAR(host(k, 0), a, 1e-13 * a);
    EXPECT_NEAR(host(k, 1), jkr_normal_force(law, a), 1e-13 * law.pull_off_force_N);
    EXPECT_NEAR(host(k, 2), slide, 1e-13 * std::fabs(slide) + 1e-30);
  }
  // And the numbers are the physics: the equilibrium radius is a0.
  EXPECT_NEAR(jkr_contact_radius(law, law.delta0_m) / law.a0_m, 1.0, 1e-12);
}

TEST(PhysicsInKokkos, TheKokkosFlavourOfAFormulaIsADifferentFunctionFromTheHostOne) {
  // Were both flavours one name, this binary would hold two inline definitions of it (Kokkos's math
  // here, std:: there) and the linker would keep one of them for both translation units.
  double (*const formula)(const ContactLaw&, const double&) = &jkr_contact_radius<double>;
  EXPECT_NE(reinterpret_cast<const void*>(formula), host_flavour_of_jkr_contact_radius());
}

}  // namespace
}  // namespace dustagg

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  dustagg::KokkosSession kokkos;  // every suite of this program runs on Kokkos
  kokkos.start();
  return RUN_ALL_TESTS();
}
