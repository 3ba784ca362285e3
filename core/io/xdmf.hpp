// An XDMF sidecar for a dustagg H5MD trajectory, so ParaView, VisIt and meshio open it: one polyvertex
// grid per frame (positions, velocities, radii) in a temporal collection.
#pragma once

#include <string>
#include <vector>

#include "physics/wall_interaction.hpp"

namespace dustagg {

// Adds to the closed trajectory `h5_path` a group /xdmf with each frame's positions and velocities as
// HDF5 virtual datasets (views of the H5MD time series, no copy: readers such as meshio take only whole
// datasets, not hyperslabs), the vertex list and the radii, then writes `xdmf_path` referring to them
// by the trajectory's file name (the sidecar lies beside it). Throws std::runtime_error naming the file.
void write_xdmf(const std::string& h5_path, const std::string& xdmf_path);

// The walls of the run as quadrilaterals (each wall's plane over the first frame's particles, 2 radii
// beyond them, side walls up to their top), stored in the trajectory's /xdmf group and described by
// their own sidecar `xdmf_path` (a second file, so that time-series readers still find one mesh in the
// particles' sidecar). Throws std::runtime_error naming the file.
void write_walls_xdmf(const std::string& h5_path, const std::string& xdmf_path, const std::vector<Wall>& walls);

}  // namespace dustagg
