// The address of the host flavour of jkr_contact_radius<double> (see host_flavour.cpp).
#pragma once

namespace dustagg {
const void* host_flavour_of_jkr_contact_radius();
}
