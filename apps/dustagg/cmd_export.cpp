// `dustagg export FILE.h5 --format csv|xyz --output FILE`: samples for other tools.
#include <fmt/format.h>
#include <fmt/os.h>
#include <memory>

#include "analysis/structure.hpp"
#include "commands.hpp"
#include "io/atomic_output.hpp"
#include "io/sample_io.hpp"
#include "option_checks.hpp"

namespace dustagg::app {
namespace {

struct ExportOptions {
  std::string file, output, format = "csv";
  long frame = -1;
  std::string material_file;
  bool overwrite = false;
};

void run_export(const ExportOptions& o) {
  const Material mat = material_from_option(o.material_file);
  StagedFile staged(o.output, o.overwrite);
  const Sample s = read_sample(o.file, o.frame >= 0 ? std::optional<long>(o.frame) : std::nullopt);
  const Fragments f = find_fragments(s.position_m.size(), find_contacts(s, mat), s.floor_y_m.has_value());
  {
    auto out = fmt::output_file(staged.staging().string());
    // Velocities as stored (a generated sample's are zero); ids are the particles' indices in the file.
    const auto velocity = [&](std::size_t i) { return i < s.velocity_m_s.size() ? s.velocity_m_s[i] : Vec3(Vec3::Zero()); };
    if (o.format == "csv") {
      out.print("# dustagg export of {} ({}, seed {}), frame at t = {:.17g} s; SI units\nid,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,radius_m,fragment\n",
                o.file, s.kind, s.seed, s.time_s);
      for (std::size_t i = 0; i < s.position_m.size(); ++i) {
        const Vec3 &p = s.position_m[i], v = velocity(i);
        out.print("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n", i, p.x(), p.y(), p.z(), v.x(), v.y(), v.z(),
                  mat.radius_m, f.label[i]);
      }
    } else {
      // Extended XYZ (read by OVITO, ASE): positions in metres (units=m: ASE would assume angstrom), velocities
      // in m/s, a radius, an id and a fragment per monomer, the frame's time in seconds.
      out.print("{}\nProperties=species:S:1:pos:R:3:velo:R:3:radius:R:1:id:I:1:fragment:I:1 units=m velocity_units=m/s "
                "Time={:.17g} time_units=s kind={} seed={}\n",
                s.position_m.size(), s.time_s, s.kind, s.seed);
      for (std::size_t i = 0; i < s.position_m.size(); ++i) {
        const Vec3 &p = s.position_m[i], v = velocity(i);
        out.print("Si {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {} {}\n", p.x(), p.y(), p.z(), v.x(), v.y(), v.z(),
                  mat.radius_m, i, f.label[i]);
      }
    }
  }
  staged.commit();
}

}  // namespace

void add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand("export", "Write a sample or trajectory frame as CSV or extended XYZ");
  cmd->add_option("file", o->file, "Sample or trajectory file (HDF5, H5MD)")->required();
  cmd->add_option("--format", o->format, "csv or xyz (extended XYZ)")->check(CLI::IsMember({"csv", "xyz"}));
  cmd->add_option("--output", o->output, "File to write")->required();
  cmd->add_option("--frame", o->frame, "Frame (default: the last)")->check(non_negative_whole_number);
  cmd->add_option("--material", o->material_file, "Material file (for the monomer radius); default: silicate");
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing file");
  cmd->callback([o] { run_export(*o); });
}

}  // namespace dustagg::app
