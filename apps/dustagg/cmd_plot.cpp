// `dustagg plot DIR`: the figures of an erosion sweep (or of the accuracy benchmark) in DIR/figures, drawn
// by the Python package apps/python/dustagg (matplotlib: PDF, SVG and PNG), and renders of each point's
// first target before and after its barrages (the paper's Fig. 4) by the sphere renderer.
// `dustagg plot DIR DIR ... --output OUT`: the figures that set several sweeps side by side, in OUT/figures.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "io/atomic_output.hpp"
#include "io/sample_io.hpp"
#include "python_tool.hpp"
#include "render/sphere_renderer.hpp"

namespace dustagg::app {
namespace {

namespace fs = std::filesystem;

struct PlotCommandOptions {
  std::vector<std::string> directories;
  std::string output;
  int width_px = 800;
};

// Before and after pictures, coloured by height, with the sweep's monomer radius.
std::vector<std::string> render_targets(const fs::path& dir, int width_px) {
  std::vector<std::string> written;
  const fs::path runs = dir / "runs", out = dir / "figures";
  if (!fs::is_directory(runs)) return written;
  fs::create_directories(out);
  const Material mat = sweep_of_output(dir).sweep.variants.front().material;
  std::vector<fs::path> samples;
  for (const auto& entry : fs::directory_iterator(runs))
    if (entry.path().extension() == ".h5") samples.push_back(entry.path());
  std::sort(samples.begin(), samples.end());
  for (const fs::path& path : samples) {
    const Sample s = read_sample(path.string());
    double lo = 1e300, hi = -1e300;
    for (const Vec3& x : s.position_m) lo = std::min(lo, x.y()), hi = std::max(hi, x.y());
    std::vector<std::array<double, 3>> colours;
    for (const Vec3& x : s.position_m) colours.push_back(ramp_colour(hi > lo ? (x.y() - lo) / (hi - lo) : 0.5));
    const std::string name = path.stem().string() + ".png";
    StagedFile staged(out / name, /*overwrite=*/true);
    write_png(staged.staging().string(), render_spheres(s.position_m, mat.radius_m, colours, View::iso, width_px));
    staged.commit();
    written.push_back(name);
  }
  return written;
}

void run_plot(const PlotCommandOptions& o) {
  const PythonSearch python = find_python();
  if (!python.found) throw std::runtime_error(python.problem());
  // The Python side reports its own errors (one line) and exits non-zero; nothing more to add here.
  std::vector<std::string> arguments = o.directories;
  if (!o.output.empty()) arguments.insert(arguments.end(), {"--output", o.output});
  if (const int status = run_python_module(*python.found, "dustagg.plot", arguments); status != 0) std::exit(status);
  if (o.directories.size() > 1) return;  // side by side: the sweeps' own renders are drawn by plotting each
  const std::string& directory = o.directories.front();
  const std::vector<std::string> renders = render_targets(directory, o.width_px);
  if (!renders.empty()) fmt::print("{} renders in {}: {}\n", renders.size(), (fs::path(directory) / "figures").string(), fmt::join(renders, ", "));
}

}  // namespace

void add_plot_command(CLI::App& app) {
  auto o = std::make_shared<PlotCommandOptions>();
  CLI::App* cmd = app.add_subcommand("plot", "Figures (PDF, SVG, PNG) of an erosion sweep's or the accuracy benchmark's output directory");
  cmd->add_option("directory", o->directories, "Output directory of dustagg erode or dustagg_bench_accuracy; several sweeps: set side by side")
      ->required();
  cmd->add_option("--output", o->output, "With several directories: where their figures go (OUT/figures)");
  cmd->add_option("--width", o->width_px, "Width of the before/after renders in pixels")->check(CLI::Range(200, 4000))->capture_default_str();
  cmd->callback([o] { run_plot(*o); });
}

}  // namespace dustagg::app
