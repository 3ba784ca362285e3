// The fits of the erosion study (physics.md §7; the paper's Figs. 7 and 10): a straight line
// eps(v) = a v + b by least squares with standard errors, the accretion-to-erosion velocity
// v_AE = -b/a with its error, and v_AE(N) = c N^p + d.
#pragma once

#include <optional>
#include <vector>

namespace dustagg {

struct LineFit {
  double slope = 0, intercept = 0;
  double slope_error = 0, intercept_error = 0, covariance = 0;  // standard errors from the residual scatter
  std::size_t points = 0;
  // v at which the line crosses zero (-b/a) and its error by linear propagation of the covariance.
  double zero_crossing() const { return -intercept / slope; }
  double zero_crossing_error() const;
};

// Ordinary least squares; needs at least 3 points at 2 or more distinct x (else nullopt).
std::optional<LineFit> fit_line(const std::vector<double>& x, const std::vector<double>& y);

struct PowerFit {
  double c = 0, p = 0, d = 0;
  double residual_rms = 0;
};

// y = c x^p + d by least squares: for each p on a fine grid the best c, d are linear; the best p is
// refined by golden-section search. Needs at least 4 points at 3 or more distinct x.
std::optional<PowerFit> fit_power_law(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace dustagg
