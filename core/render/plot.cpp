#include "render/plot.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fmt/format.h>
#include <map>

namespace dustagg {
namespace {

// 5x7 glyphs, one byte per row (bit 4 = leftmost column); lower case is drawn as upper case.
const std::map<char, std::array<std::uint8_t, 7>>& font() {
  static const std::map<char, std::array<std::uint8_t, 7>> glyphs{
      {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
      {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
      {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
      {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
      {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
      {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
      {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
      {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
      {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
      {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
      {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
      {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
      {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
      {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
      {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
      {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
      {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
      {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
      {' ', {0, 0, 0, 0, 0, 0, 0}},                       {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},
      {',', {0, 0, 0, 0, 0x0C, 0x04, 0x08}},              {'-', {0, 0, 0, 0x1F, 0, 0, 0}},
      {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},        {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
      {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},  {'/', {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0}},
      {'=', {0, 0, 0x1F, 0, 0x1F, 0, 0}},                 {':', {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}},
      {'_', {0, 0, 0, 0, 0, 0, 0x1F}},                    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
      {'^', {0x04, 0x0A, 0x11, 0, 0, 0, 0}},              {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}},
  };
  return glyphs;
}

using Colour = std::array<std::uint8_t, 3>;

class Canvas {
 public:
  Canvas(int w, int h) { image_.width = w, image_.height = h, image_.rgb.assign(3 * w * h, 255); }
  void pixel(int x, int y, const Colour& c) {
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    for (int k = 0; k < 3; ++k) image_.rgb[3 * (y * image_.width + x) + k] = c[k];
  }
  void line(double x0, double y0, double x1, double y1, const Colour& c, int thickness = 1) {
    const int steps = static_cast<int>(std::max(std::fabs(x1 - x0), std::fabs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))), y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
      for (int dx = 0; dx < thickness; ++dx)
        for (int dy = 0; dy < thickness; ++dy) pixel(x + dx - thickness / 2, y + dy - thickness / 2, c);
    }
  }
  void disc(double cx, double cy, double radius, const Colour& c) {
    for (int dy = -static_cast<int>(radius); dy <= radius; ++dy)
      for (int dx = -static_cast<int>(radius); dx <= radius; ++dx)
        if (dx * dx + dy * dy <= radius * radius) pixel(static_cast<int>(cx) + dx, static_cast<int>(cy) + dy, c);
  }
  // Text at scale 2 (10x14 pixels per glyph), left-aligned at x, top at y; vertical text reads upwards.
  void text(int x, int y, const std::string& s, const Colour& c, bool vertical = false, int scale = 2) {
    int pen = 0;
    for (char ch : s) {
      const auto it = font().find(static_cast<char>(std::toupper(static_cast<unsigned char>(ch))));
      if (it != font().end())
        for (int row = 0; row < 7; ++row)
          for (int col = 0; col < 5; ++col)
            if (it->second[row] & (0x10 >> col))
              for (int a = 0; a < scale; ++a)
                for (int b = 0; b < scale; ++b) {
                  const int u = pen + col * scale + a, v = row * scale + b;
                  if (vertical) pixel(x + v, y - u, c);
                  else pixel(x + u, y + v, c);
                }
      pen += 6 * scale;
    }
  }
  static int text_width(const std::string& s, int scale = 2) { return static_cast<int>(s.size()) * 6 * scale; }
  Image take() { return std::move(image_); }

 private:
  Image image_;
};

// About five round tick values covering [lo, hi].
std::vector<double> ticks(double lo, double hi) {
  const double raw = (hi - lo) / 5.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  std::vector<double> out;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) out.push_back(std::fabs(t) < 1e-12 * step ? 0.0 : t);
  return out;
}

// Log axes tick at whole decades (when the range spans one or more).
std::vector<double> axis_ticks(double lo, double hi, bool log) {
  if (!log || hi - lo < 1.0) return ticks(lo, hi);
  std::vector<double> out;
  for (double t = std::ceil(lo); t <= hi; t += 1.0) out.push_back(t);
  return out;
}

Colour series_colour(std::size_t k) {
  const auto c = label_colour(static_cast<int>(k) + 1);  // label 0 is the grey of the largest fragment
  return {static_cast<std::uint8_t>(255 * c[0] * 0.8), static_cast<std::uint8_t>(255 * c[1] * 0.8),
          static_cast<std::uint8_t>(255 * c[2] * 0.8)};
}

}  // namespace

Image plot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  const auto tx = [&](double x) { return o.log_x ? std::log10(x) : x; };
  const auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  const auto shown = [&](double x, double y) { return std::isfinite(y) && (!o.log_x || x > 0) && (!o.log_y || y > 0); };
  double x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300;
  for (const PlotSeries& s : series)
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!shown(s.x[k], s.y[k])) continue;
      const double e = s.y_error.empty() || !std::isfinite(s.y_error[k]) || o.log_y ? 0.0 : s.y_error[k];
      x_lo = std::min(x_lo, tx(s.x[k])), x_hi = std::max(x_hi, tx(s.x[k]));
      y_lo = std::min(y_lo, ty(s.y[k]) - e), y_hi = std::max(y_hi, ty(s.y[k]) + e);
    }
  if (x_lo > x_hi) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;  // nothing to show: empty axes
  const double x_pad = x_hi > x_lo ? 0.08 * (x_hi - x_lo) : 1.0, y_pad = y_hi > y_lo ? 0.1 * (y_hi - y_lo) : 1.0;
  x_lo -= x_pad, x_hi += x_pad, y_lo -= y_pad, y_hi += y_pad;

  Canvas canvas(o.width_px, o.height_px);
  const int left = 110, right = o.width_px - 30, top = 50, bottom = o.height_px - 80;
  const auto px = [&](double x) { return left + (tx(x) - x_lo) / (x_hi - x_lo) * (right - left); };
  const auto py = [&](double y) { return bottom - (ty(y) - y_lo) / (y_hi - y_lo) * (bottom - top); };
  const auto py_axis = [&](double t) { return bottom - (t - y_lo) / (y_hi - y_lo) * (bottom - top); };
  const Colour black{0, 0, 0}, grey{200, 200, 200};
  for (double t : axis_ticks(x_lo, x_hi, o.log_x)) {
    const double x = left + (t - x_lo) / (x_hi - x_lo) * (right - left);
    canvas.line(x, top, x, bottom, grey);
    const std::string label = o.log_x ? fmt::format("{:g}", std::pow(10.0, t)) : fmt::format("{:g}", t);
    canvas.text(static_cast<int>(x) - Canvas::text_width(label) / 2, bottom + 8, label, black);
  }
  for (double t : axis_ticks(y_lo, y_hi, o.log_y)) {
    canvas.line(left, py_axis(t), right, py_axis(t), grey);
    const std::string label = o.log_y ? fmt::format("{:g}", std::pow(10.0, t)) : fmt::format("{:g}", t);
    canvas.text(left - 8 - Canvas::text_width(label), static_cast<int>(py_axis(t)) - 7, label, black);
  }
  if (!o.log_y && y_lo < 0 && y_hi > 0) canvas.line(left, py(0), right, py(0), black);
  canvas.line(left, top, left, bottom, black, 2);
  canvas.line(left, bottom, right, bottom, black, 2);
  canvas.text((left + right - Canvas::text_width(o.title)) / 2, 14, o.title, black);
  canvas.text((left + right - Canvas::text_width(o.x_label)) / 2, o.height_px - 34, o.x_label, black);
  canvas.text(14, (top + bottom + Canvas::text_width(o.y_label)) / 2, o.y_label, black, /*vertical=*/true);

  for (std::size_t k = 0; k < series.size(); ++k) {
    const PlotSeries& s = series[k];
    const Colour c = series_colour(k);
    if (s.curve)
      for (int u = left; u < right; ++u) {
        const auto x_at = [&](double pixel) {
          const double t = x_lo + (pixel - left) / (right - left) * (x_hi - x_lo);
          return o.log_x ? std::pow(10.0, t) : t;
        };
        const double a = py(s.curve(x_at(u))), b = py(s.curve(x_at(u + 1)));
        if (std::isfinite(a) && std::isfinite(b) && a > top && a < bottom && b > top && b < bottom) canvas.line(u, a, u + 1, b, c, 2);
      }
    for (std::size_t p = 0; p < s.x.size(); ++p) {
      if (!shown(s.x[p], s.y[p])) continue;
      if (!o.log_y && !s.y_error.empty() && std::isfinite(s.y_error[p]) && s.y_error[p] > 0) {
        canvas.line(px(s.x[p]), py(s.y[p] - s.y_error[p]), px(s.x[p]), py(s.y[p] + s.y_error[p]), c, 2);
        canvas.line(px(s.x[p]) - 5, py(s.y[p] - s.y_error[p]), px(s.x[p]) + 5, py(s.y[p] - s.y_error[p]), c, 2);
        canvas.line(px(s.x[p]) - 5, py(s.y[p] + s.y_error[p]), px(s.x[p]) + 5, py(s.y[p] + s.y_error[p]), c, 2);
      }
      canvas.disc(px(s.x[p]), py(s.y[p]), 5, c);
    }
    // Legend, top left inside the axes.
    const int ly = top + 10 + 20 * static_cast<int>(k);
    canvas.disc(left + 20, ly + 7, 5, c);
    canvas.text(left + 32, ly, s.label, c);
  }
  return canvas.take();
}

}  // namespace dustagg
