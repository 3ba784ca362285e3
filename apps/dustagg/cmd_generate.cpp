// `dustagg generate KIND`: build a sample, write it, print its structure.
#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <iostream>
#include <memory>

#include "analysis_report.hpp"
#include "commands.hpp"
#include "generators/generators.hpp"
#include "io/atomic_output.hpp"
#include "io/sample_io.hpp"
#include "option_checks.hpp"

namespace dustagg::app {
namespace {

struct GenerateOptions {
  std::string kind;
  std::int64_t n = 0;
  std::vector<double> base_um{100.0, 100.0};
  double height_um = 0.0;
  double slice_top = 0.0;
  double cut_sphere_um = 0.0;
  std::vector<double> cut_box_um;
  std::uint64_t seed = 1;
  std::string migration = "random";
  std::string material_file;
  std::string output;
  bool overwrite = false;
  bool json = false;
  std::vector<std::string> given;  // the generator options on the command line, as scene keys (n, base_um, ...)
};

// A generator option's scene key ("base_um") as the command line spells it ("--base-um").
std::string option_name(std::string key) {
  std::replace(key.begin(), key.end(), '_', '-');
  return "--" + key;
}

void run_generate(const GenerateOptions& o) {
  GeneratorOptions g;
  g.kind = o.kind;
  g.n = o.n;
  g.base_x_m = o.base_um.at(0) * 1e-6;
  g.base_z_m = o.base_um.at(1) * 1e-6;
  g.target_height_m = o.height_um * 1e-6;
  g.slice_top_fraction = o.slice_top;
  g.cut_sphere_radius_m = o.cut_sphere_um * 1e-6;
  if (!o.cut_box_um.empty()) g.cut_box_m = 1e-6 * Vec3(o.cut_box_um.at(0), o.cut_box_um.at(1), o.cut_box_um.at(2));
  g.seed = o.seed;
  g.migration = o.migration == "closest" ? MigrationChoice::closest
                : o.migration == "interior" ? MigrationChoice::interior : MigrationChoice::random;
  const Material mat = material_from_option(o.material_file);
  try {
    check_options_given(g, o.given);
    validate(g, mat);
  } catch (const GeneratorOptionError& e) {
    throw std::invalid_argument(e.key == "generator" ? e.what() : option_name(e.key) + " " + e.what());
  }
  std::unique_ptr<StagedFile> staged;
  if (!o.output.empty()) staged = std::make_unique<StagedFile>(o.output, o.overwrite);  // refuse early
  const auto start = std::chrono::steady_clock::now();
  const Sample sample = generate(g, mat);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json report = structure_report(sample, analyze_structure(sample, mat));
  report["generation_time_s"] = seconds;
  if (staged) {
    write_sample(staged->staging().string(), sample, mat);
    staged->commit();
    report["output"] = o.output;
  }
  if (o.json) std::cout << report.dump() << "\n";
  else {
    print_structure(report);
    fmt::print("generated in         {:.3f} s\n", seconds);
  }
}

}  // namespace

void add_generate_command(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand("generate", "Build a sample: rbd cake, pca/bpca/bam1/bam2/bcca aggregate");
  cmd->add_option("kind", o->kind, "Generator")->required()->check(CLI::IsMember(generator_kinds()));
  cmd->add_option("--n", o->n, "Number of monomers (bcca: a power of two)");
  cmd->add_option("--base-um", o->base_um, "rbd: base of the cake, LX LZ in um")->expected(2);
  cmd->add_option("--height-um", o->height_um, "rbd: deposit until this height instead of --n monomers");
  cmd->add_option("--slice-top", o->slice_top, "rbd: remove this fraction of the height from the top");
  cmd->add_option("--cut-sphere-um", o->cut_sphere_um, "aggregates: keep a sphere of this radius about the centre of mass");
  cmd->add_option("--cut-box-um", o->cut_box_um, "aggregates: keep a box with these edges (X Y Z, um) about the centre of mass")
      ->expected(3);
  cmd->add_option("--seed", o->seed, "Random seed (every draw comes from it)")->check(non_negative_whole_number);
  cmd->add_option("--migration", o->migration, "bam1/bam2: which valid migration to take")
      ->check(CLI::IsMember({"random", "closest", "interior"}));
  cmd->add_option("--material", o->material_file, "Material file (TOML with units); default: silicate");
  cmd->add_option("--output", o->output, "Write the sample here (HDF5, H5MD layout)");
  cmd->add_flag("--overwrite", o->overwrite, "Replace an existing --output file");
  cmd->add_flag("--json", o->json, "Print the analysis as one JSON object");
  cmd->callback([o, cmd] {
    for (const char* key : {"n", "base_um", "height_um", "slice_top", "cut_sphere_um", "cut_box_um", "migration"})
      if (cmd->get_option(option_name(key))->count() > 0) o->given.emplace_back(key);
    run_generate(*o);
  });
}

}  // namespace dustagg::app
