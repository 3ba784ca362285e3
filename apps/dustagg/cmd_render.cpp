// `dustagg render FILE.h5 --output PICTURE.png`: monomers as shaded spheres.
#include <algorithm>
#include <fmt/format.h>
#include <memory>

#include "analysis/structure.hpp"
#include "commands.hpp"
#include "io/atomic_output.hpp"
#include "io/sample_io.hpp"
#include "option_checks.hpp"
#include "render/sphere_renderer.hpp"

namespace dustagg::app {
namespace {

struct RenderOptions {
  std::string file, output;
  std::string view = "iso", color_by = "depth";
  int width_px = 1200;
  long frame = -1;
  std::string material_file;
  bool overwrite = false;
};

std::vector<std::array<double, 3>> colours(const Sample& s, const Material& mat, const std::string& by, View view) {
  const std::size_t n = s.position_m.size();
  std::vector<std::array<double, 3>> out(n);
  if (by == "depth") {
    const Vec3 toward = view_direction(view);
    double lo = 1e300, hi = -1e300;
    for (const Vec3& p : s.position_m) lo = std::min(lo, p.dot(toward)), hi = std::max(hi, p.dot(toward));
    for (std::size_t i = 0; i < n; ++i) out[i] = ramp_colour(hi > lo ? (s.position_m[i].dot(toward) - lo) / (hi - lo) : 0.5);
    return out;
  }
  const ContactGraph graph = find_contacts(s, mat);
  if (by == "coordination") {
    std::vector<int> count(n, 0);
    for (const auto& [i, j] : graph.pairs) ++count[i], ++count[j];
    for (int i : graph.on_floor) ++count[i];
    for (std::size_t i = 0; i < n; ++i) out[i] = ramp_colour(std::min(count[i], 8) / 8.0);  // 0 .. 8+ contacts
    return out;
  }
  const Fragments f = find_fragments(n, graph, s.floor_y_m.has_value());
  for (std::size_t i = 0; i < n; ++i) out[i] = label_colour(f.label[i]);
  return out;
}

void run_render(const RenderOptions& o) {
  const Material mat = material_from_option(o.material_file);
  const View view = o.view == "x" ? View::x : o.view == "y" ? View::y : o.view == "z" ? View::z : View::iso;
  StagedFile staged(o.output, o.overwrite);
  const Sample s = read_sample(o.file, o.frame >= 0 ? std::optional<long>(o.frame) : std::nullopt);
  if (s.position_m.empty()) throw std::runtime_error(fmt::format("'{}' holds no monomers", o.file));
  write_png(staged.staging().string(), render_spheres(s.position_m, mat.radius_m, colours(s, mat, o.color_by, view), view, o.width_px));
  staged.commit();
  fmt::print("wrote {} ({} monomers, view {}, colour by {})\n", o.output, s.position_m.size(), o.view, o.color_by);
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Draw a sample or trajectory frame as shaded spheres (PNG)");
  cmd->add_option("file", o->file, "Sample or trajectory file (HDF5, H5MD)")->required();
  cmd->add_option("--output", o->output, "PNG file to write")->required();
  cmd->add_option("--view", o->view, "Looking along -x, -y, -z, or from the (1,1,1) corner")
      ->check(CLI::IsMember({"x", "y", "z", "iso"}));
  cmd->add_option("--color-by", o->color_by, "Colour of each monomer")->check(CLI::IsMember({"depth", "coordination", "fragment"}));
  cmd->add_option("--width", o->width_px, "Picture width in pixels")->check(CLI::Range(16, 16384));
  cmd->add_option("--frame", o->frame, "Frame (default: the last)")->check(non_negative_whole_number);
  cmd->add_option("--material", o->material_file, "Material file (for the monomer radius); default: silicate");
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing picture");
  cmd->callback([o] { run_render(*o); });
}

}  // namespace dustagg::app
