// The results of a sweep: one row per barrage of every run with every parameter, written per run as
// JSON (so an interrupted sweep keeps what finished) and together as CSV and HDF5 tables; and the fits.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "erosion/experiment.hpp"
#include "erosion/fits.hpp"

namespace dustagg {

// A table cell: a count or seed (whole number), a measured value, or text.
using Cell = std::variant<std::int64_t, double, std::string>;

struct ResultRow {
  std::vector<std::pair<std::string, Cell>> cells;  // in column order
  double number(const std::string& column) const;   // a whole number or a value; throws if absent or text
  const std::string& text(const std::string& column) const;
};

std::vector<ResultRow> result_rows(const Sweep& sweep, const SweepRun& run, const ExperimentResult& result,
                                   const std::string& backend);

// Atomic writes; reading names the file and the problem when it is corrupt.
void write_run_file(const std::string& path, const std::vector<ResultRow>& rows);
std::vector<ResultRow> read_run_file(const std::string& path);
void write_results_csv(const std::string& path, const std::vector<ResultRow>& rows);
void write_results_h5(const std::string& path, const std::vector<ResultRow>& rows);

// eps(v) per (target, variant, projectile size) over the first barrages, and v_AE(N) per (target, variant).
struct EpsilonFit {
  std::string target, variant;
  int projectile_size = 1;
  std::optional<LineFit> line;
  std::size_t left_out = 0;  // barrages ended by max_duration with projectiles that never arrived
};
struct CrossoverFit {
  std::string target, variant;
  std::vector<double> sizes, crossovers;
  std::optional<PowerFit> power;
};
struct SweepFits {
  std::vector<EpsilonFit> epsilon;
  std::vector<CrossoverFit> crossover;
};
// A barrage that ran out of time with projectiles still on their way did not measure what it was set up
// to: it is left out of the fits (counted in left_out) unless include_unresolved.
bool unresolved_barrage(const ResultRow& row);
SweepFits fit_sweep(const std::vector<ResultRow>& rows, bool include_unresolved = false);
void write_fits(const std::string& json_path, const std::string& csv_path, const SweepFits& fits);

}  // namespace dustagg
