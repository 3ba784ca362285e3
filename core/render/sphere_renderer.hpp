// Pictures of samples: monomers drawn as shaded spheres (orthographic view, depth buffer, Lambert
// shading), coloured by depth, coordination number or fragment, like Fig. 6 of the erosion paper.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "physics/portability.hpp"

namespace dustagg {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // row-major, 3 bytes per pixel, top row first
};

enum class View { x, y, z, iso };  // looking along -x, -y, -z, or from the (1, 1, 1) corner

// Unit vector from the scene towards the viewer.
Vec3 view_direction(View view);

// Monomers of radius radius_m at the given centres, each with its colour; the picture is `width_px`
// wide and as tall as the sample's projected shape requires.
Image render_spheres(const std::vector<Vec3>& centres, double radius_m, const std::vector<std::array<double, 3>>& colour,
                     View view, int width_px);

// Colour maps: a smooth ramp for a value in [0, 1], and distinct colours for labels.
std::array<double, 3> ramp_colour(double t);
std::array<double, 3> label_colour(int label);

// Writes an 8-bit RGB PNG. Throws std::runtime_error if the file cannot be written.
void write_png(const std::string& path, const Image& image);

}  // namespace dustagg
