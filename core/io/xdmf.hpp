// An XDMF sidecar for a dustagg H5MD trajectory, so ParaView (and VisIt) open it: one polyvertex grid
// per frame reading positions and velocities from the HDF5 file, in a temporal collection.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace dustagg {

// Writes `xdmf_path` for `h5_file_name` (as referenced from the sidecar, normally just its file name).
void write_xdmf(const std::string& xdmf_path, const std::string& h5_file_name, std::size_t n_particles,
                const std::vector<double>& frame_times_s);

}  // namespace dustagg
