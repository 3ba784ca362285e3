#include "render/sphere_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <limits>
#include <png.h>
#include <stdexcept>

namespace dustagg {
namespace {

struct Camera {
  Vec3 right, up, toward;  // toward: from the scene to the viewer
};

Camera camera_for(View view) {
  switch (view) {
    case View::x: return {Vec3(0, 0, -1), Vec3(0, 1, 0), Vec3(1, 0, 0)};
    case View::y: return {Vec3(1, 0, 0), Vec3(0, 0, -1), Vec3(0, 1, 0)};
    case View::z: return {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    case View::iso: break;
  }
  const Vec3 toward = Vec3(1, 1, 1).normalized();
  const Vec3 right = Vec3(0, 1, 0).cross(toward).normalized();
  return {right, toward.cross(right), toward};
}

}  // namespace

Vec3 view_direction(View view) { return camera_for(view).toward; }

std::array<double, 3> ramp_colour(double t) {
  // Dark blue -> teal -> yellow, readable in grey scale too.
  t = std::clamp(t, 0.0, 1.0);
  return {0.15 + 0.8 * t * t, 0.2 + 0.65 * t, 0.55 + 0.3 * std::sin(math::pi() * t) - 0.45 * t};
}

std::array<double, 3> label_colour(int label) {
  static const std::array<std::array<double, 3>, 8> palette{{{0.75, 0.75, 0.78}, {0.85, 0.33, 0.10},
                                                             {0.00, 0.45, 0.74}, {0.93, 0.69, 0.13},
                                                             {0.49, 0.18, 0.56}, {0.47, 0.67, 0.19},
                                                             {0.30, 0.75, 0.93}, {0.64, 0.08, 0.18}}};
  return palette[static_cast<std::size_t>(label) % palette.size()];
}

Image render_spheres(const std::vector<Vec3>& centres, double radius_m, const std::vector<std::array<double, 3>>& colour,
                     View view, int width_px) {
  const Camera cam = camera_for(view);
  double u0 = std::numeric_limits<double>::max(), u1 = -u0, v0 = u0, v1 = -u0;
  for (const Vec3& c : centres) {
    u0 = std::min(u0, c.dot(cam.right)), u1 = std::max(u1, c.dot(cam.right));
    v0 = std::min(v0, c.dot(cam.up)), v1 = std::max(v1, c.dot(cam.up));
  }
  const double margin = 2.0 * radius_m;
  u0 -= margin, u1 += margin, v0 -= margin, v1 += margin;
  const double scale = width_px / (u1 - u0);  // pixels per metre
  Image img;
  img.width = width_px;
  img.height = std::max(1, static_cast<int>(std::ceil((v1 - v0) * scale)));
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 255);
  std::vector<double> depth(static_cast<std::size_t>(img.width) * img.height, -std::numeric_limits<double>::max());
  const Vec3 light = (cam.toward + 0.5 * cam.up - 0.4 * cam.right).normalized();
  const double radius_px = radius_m * scale;
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const double cu = (centres[k].dot(cam.right) - u0) * scale, cv = (v1 - centres[k].dot(cam.up)) * scale;
    const double cz = centres[k].dot(cam.toward) * scale;
    const int x0 = std::max(0, static_cast<int>(cu - radius_px)), x1 = std::min(img.width - 1, static_cast<int>(cu + radius_px) + 1);
    const int y0 = std::max(0, static_cast<int>(cv - radius_px)), y1 = std::min(img.height - 1, static_cast<int>(cv + radius_px) + 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = (x + 0.5 - cu) / radius_px, dy = (cv - (y + 0.5)) / radius_px;
        const double rho2 = dx * dx + dy * dy;
        if (rho2 >= 1.0) continue;
        const double dz = std::sqrt(1.0 - rho2);
        const std::size_t pixel = static_cast<std::size_t>(y) * img.width + x;
        if (cz + dz * radius_px <= depth[pixel]) continue;
        depth[pixel] = cz + dz * radius_px;
        const Vec3 normal = dx * cam.right + dy * cam.up + dz * cam.toward;
        const double shade = 0.25 + 0.75 * std::max(0.0, normal.dot(light));
        for (int c = 0; c < 3; ++c)
          img.rgb[3 * pixel + c] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(colour[k][c] * shade, 0.0, 1.0)));
      }
  }
  return img;
}

void write_png(const std::string& path, const Image& image) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw std::runtime_error(fmt::format("cannot write picture '{}'", path));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    throw std::runtime_error(fmt::format("cannot encode picture '{}'", path));
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(image.rgb.data() + static_cast<std::size_t>(y) * image.width * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) throw std::runtime_error(fmt::format("cannot write picture '{}'", path));
}

}  // namespace dustagg
