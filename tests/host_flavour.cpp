// The host flavour of a formula, from a translation unit that is not a Kokkos one (no kokkos_compat.hpp):
// test_physics_in_kokkos.cpp checks that its Kokkos flavour is a different function.
#include "host_flavour.hpp"

#include "physics/jkr.hpp"

namespace dustagg {

const void* host_flavour_of_jkr_contact_radius() {
  double (*const formula)(const ContactLaw&, const double&) = &jkr_contact_radius<double>;
  return reinterpret_cast<const void*>(formula);
}

}  // namespace dustagg
