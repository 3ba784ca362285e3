// `dustagg plot DIR`: the figures of an erosion sweep as PNG in DIR/figures: eps against v with error
// bars and the fitted lines (the paper's Fig. 7), eps against cumulative projectile mass for passivation
// series (Figs. 3, 5, 8), v_AE against projectile size (Fig. 10), and renders of each point's first
// target before and after its barrages (Fig. 4).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <memory>

#include "commands.hpp"
#include "erosion/results.hpp"
#include "io/atomic_output.hpp"
#include "io/sample_io.hpp"
#include "render/plot.hpp"

namespace dustagg::app {
namespace {

namespace fs = std::filesystem;

struct PlotCommandOptions {
  std::string directory;
  int width_px = 800;
};

// Mean and standard error of the mean of a group of values.
struct MeanError {
  double mean = 0, error = 0;
};
MeanError mean_error(const std::vector<double>& v) {
  MeanError m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  if (v.size() > 1) {
    double var = 0;
    for (double x : v) var += (x - m.mean) * (x - m.mean);
    m.error = std::sqrt(var / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  }
  return m;
}

std::string series_name(const ResultRow& row) {
  const int size = static_cast<int>(row.number("projectile_size"));
  return size == 1 ? fmt::format("{} {}", row.text("target"), row.text("variant"))
                   : fmt::format("{} {} N={}", row.text("target"), row.text("variant"), size);
}

// Points (x, mean y +- error) of one series, grouping the rows with equal x.
PlotSeries grouped(const std::string& label, const std::vector<std::pair<double, double>>& xy) {
  std::map<double, std::vector<double>> by_x;
  for (const auto& [x, y] : xy) by_x[x].push_back(y);
  PlotSeries s;
  s.label = label;
  for (const auto& [x, ys] : by_x) {
    const MeanError m = mean_error(ys);
    s.x.push_back(x), s.y.push_back(m.mean), s.y_error.push_back(m.error);
  }
  return s;
}

void save(const fs::path& path, const Image& image) {
  StagedFile staged(path, /*overwrite=*/true);
  write_png(staged.staging().string(), image);
  staged.commit();
}

void run_plot(const PlotCommandOptions& o) {
  const fs::path dir(o.directory), runs = dir / "runs";
  if (!fs::is_directory(runs)) throw std::runtime_error(fmt::format("'{}' is not the output of dustagg erode (no runs/)", o.directory));
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(runs))
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<ResultRow> rows;
  for (const fs::path& f : files)
    for (const ResultRow& row : read_run_file(f.string())) rows.push_back(row);
  if (rows.empty()) throw std::runtime_error(fmt::format("'{}' holds no finished runs", o.directory));
  const fs::path out = dir / "figures";
  fs::create_directories(out);
  std::vector<std::string> written;

  // eps(v) per (target, variant, size) over the first barrages, with the fitted lines.
  const SweepFits fits = fit_sweep(rows);
  std::vector<PlotSeries> series;
  for (const EpsilonFit& f : fits.epsilon) {
    std::vector<std::pair<double, double>> xy;
    for (const ResultRow& row : rows)
      if (row.number("barrage") == 1.0 && row.text("target") == f.target && row.text("variant") == f.variant &&
          static_cast<int>(row.number("projectile_size")) == f.projectile_size)
        xy.emplace_back(row.number("velocity_m_s"), row.number("epsilon"));
    PlotSeries s = grouped(f.projectile_size == 1 ? fmt::format("{} {}", f.target, f.variant)
                                                  : fmt::format("{} {} N={}", f.target, f.variant, f.projectile_size), xy);
    if (f.line) {
      const LineFit line = *f.line;
      s.curve = [line](double v) { return line.slope * v + line.intercept; };
    }
    series.push_back(s);
  }
  save(out / "epsilon_vs_velocity.png", plot(series, {"Erosion efficiency (first barrage)", "Impact velocity (m/s)", "Epsilon", false, false, o.width_px, 560}));
  written.push_back("epsilon_vs_velocity.png");

  // Passivation: eps against the cumulative projectile mass (monomers), per series and velocity.
  if (std::any_of(rows.begin(), rows.end(), [](const ResultRow& r) { return r.number("barrage") > 1.0; })) {
    std::map<std::string, std::vector<std::pair<double, double>>> eps_mass;
    for (const ResultRow& row : rows)
      eps_mass[fmt::format("{} {:g} m/s", series_name(row), row.number("velocity_m_s"))].emplace_back(
          row.number("cumulative_projectile_monomers"), row.number("epsilon"));
    series.clear();
    for (const auto& [label, xy] : eps_mass) series.push_back(grouped(label, xy));
    save(out / "passivation.png", plot(series, {"Passivation", "Cumulative projectile mass (monomers)", "Epsilon", false, false, o.width_px, 560}));
    written.push_back("passivation.png");
  }

  // v_AE against projectile size, with c N^p + d.
  series.clear();
  for (const CrossoverFit& c : fits.crossover) {
    if (c.sizes.size() < 2) continue;
    PlotSeries s;
    s.label = fmt::format("{} {}", c.target, c.variant);
    s.x = c.sizes, s.y = c.crossovers;
    if (c.power) {
      const PowerFit p = *c.power;
      s.curve = [p](double n) { return p.c * std::pow(n, p.p) + p.d; };
    }
    series.push_back(s);
  }
  if (!series.empty()) {
    save(out / "crossover_vs_size.png", plot(series, {"Accretion to erosion velocity", "Projectile size N (monomers)", "v_AE (m/s)", true, false, o.width_px, 560}));
    written.push_back("crossover_vs_size.png");
  }

  // Before and after pictures, coloured by height, with the sweep's monomer radius.
  const Material mat = sweep_of_output(dir).sweep.variants.front().material;
  for (const auto& entry : fs::directory_iterator(runs)) {
    if (entry.path().extension() != ".h5") continue;
    const Sample s = read_sample(entry.path().string());
    if (s.position_m.empty()) continue;
    double lo = 1e300, hi = -1e300;
    for (const Vec3& x : s.position_m) lo = std::min(lo, x.y()), hi = std::max(hi, x.y());
    std::vector<std::array<double, 3>> colours;
    for (const Vec3& x : s.position_m) colours.push_back(ramp_colour(hi > lo ? (x.y() - lo) / (hi - lo) : 0.5));
    save(out / (entry.path().stem().string() + ".png"), render_spheres(s.position_m, mat.radius_m, colours, View::iso, o.width_px));
    written.push_back(entry.path().stem().string() + ".png");
  }
  fmt::print("{} figures in {}: {}\n", written.size(), out.string(), fmt::join(written, ", "));
}

}  // namespace

void add_plot_command(CLI::App& app) {
  auto o = std::make_shared<PlotCommandOptions>();
  CLI::App* cmd = app.add_subcommand("plot", "Figures of an erosion sweep's output directory (PNG)");
  cmd->add_option("directory", o->directory, "Output directory of dustagg erode")->required();
  cmd->add_option("--width", o->width_px, "Figure width in pixels")->check(CLI::Range(200, 4000));
  cmd->callback([o] { run_plot(*o); });
}

}  // namespace dustagg::app
