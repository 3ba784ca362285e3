#include "erosion/fits.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace dustagg {

double LineFit::zero_crossing_error() const {
  // v = -b/a: dv/da = b/a^2, dv/db = -1/a.
  const double da = intercept / (slope * slope), db = -1.0 / slope;
  return std::sqrt(std::max(0.0, da * da * slope_error * slope_error + db * db * intercept_error * intercept_error +
                                     2.0 * da * db * covariance));
}

std::optional<LineFit> fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 3 || std::set<double>(x.begin(), x.end()).size() < 2) return std::nullopt;
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n; ++k) mx += x[k], my += y[k];
  mx /= n, my /= n;
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < n; ++k) sxx += (x[k] - mx) * (x[k] - mx), sxy += (x[k] - mx) * (y[k] - my);
  LineFit f;
  f.points = n;
  f.slope = sxy / sxx;
  f.intercept = my - f.slope * mx;
  double rss = 0;
  for (std::size_t k = 0; k < n; ++k) rss += std::pow(y[k] - f.intercept - f.slope * x[k], 2);
  const double s2 = rss / static_cast<double>(n - 2);  // residual variance, n - 2 degrees of freedom
  f.slope_error = std::sqrt(s2 / sxx);
  f.intercept_error = std::sqrt(s2 * (1.0 / n + mx * mx / sxx));
  f.covariance = -mx * s2 / sxx;
  return f;
}

namespace {
// Best c, d for a fixed p, and the residual sum of squares.
PowerFit linear_part(const std::vector<double>& x, const std::vector<double>& y, double p) {
  std::vector<double> u(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) u[k] = std::pow(x[k], p);
  double mu = 0, my = 0;
  for (std::size_t k = 0; k < x.size(); ++k) mu += u[k], my += y[k];
  mu /= x.size(), my /= x.size();
  double suu = 0, suy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) suu += (u[k] - mu) * (u[k] - mu), suy += (u[k] - mu) * (y[k] - my);
  PowerFit f;
  f.p = p;
  f.c = suu > 0 ? suy / suu : 0.0;
  f.d = my - f.c * mu;
  double rss = 0;
  for (std::size_t k = 0; k < x.size(); ++k) rss += std::pow(y[k] - f.c * u[k] - f.d, 2);
  f.residual_rms = std::sqrt(rss / x.size());
  return f;
}
}  // namespace

std::optional<PowerFit> fit_power_law(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() < 4 || std::set<double>(x.begin(), x.end()).size() < 3) return std::nullopt;
  if (std::any_of(x.begin(), x.end(), [](double v) { return !(v > 0); })) return std::nullopt;
  double best_p = 0.01;
  double best = linear_part(x, y, best_p).residual_rms;
  for (double p = -3.0; p <= 3.0; p += 0.01) {
    if (std::fabs(p) < 1e-9) continue;  // p = 0 makes c and d one constant
    const double rms = linear_part(x, y, p).residual_rms;
    if (rms < best) best = rms, best_p = p;
  }
  double lo = best_p - 0.01, hi = best_p + 0.01;
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int k = 0; k < 60; ++k) {
    const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    if (linear_part(x, y, a).residual_rms < linear_part(x, y, b).residual_rms) hi = b;
    else lo = a;
  }
  return linear_part(x, y, 0.5 * (lo + hi));
}

}  // namespace dustagg
