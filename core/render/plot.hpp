// Simple scientific plots as PNG, without a plotting library: axes with numeric ticks, points with
// error bars, lines, a title, axis labels and a legend, drawn with a built-in 5x7 pixel font.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "render/sphere_renderer.hpp"

namespace dustagg {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y, y_error;  // y_error empty: no error bars
  std::function<double(double)> curve;  // drawn across the x range when set (a fit)
};

struct PlotOptions {
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
  int width_px = 800, height_px = 560;
};

Image plot(const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace dustagg
