// An XDMF sidecar for a dustagg H5MD trajectory, so ParaView, VisIt and meshio open it: one polyvertex
// grid per frame (positions, velocities, radii) in a temporal collection.
#pragma once

#include <string>

namespace dustagg {

// Adds to the closed trajectory `h5_path` a group /xdmf with each frame's positions and velocities as
// HDF5 virtual datasets (views of the H5MD time series, no copy: readers such as meshio take only whole
// datasets, not hyperslabs), the vertex list and the radii, then writes `xdmf_path` referring to them
// by the trajectory's file name (the sidecar lies beside it). Throws std::runtime_error naming the file.
void write_xdmf(const std::string& h5_path, const std::string& xdmf_path);

}  // namespace dustagg
