// `dustagg analyze FILE.h5`: the structure of a stored sample or of one frame of a trajectory.
#include <iostream>
#include <memory>

#include "analysis_report.hpp"
#include "commands.hpp"
#include "io/sample_io.hpp"
#include "option_checks.hpp"

namespace dustagg::app {
namespace {

struct AnalyzeOptions {
  std::string file;
  long frame = -1;  // -1: the last
  std::string material_file;
  bool json = false;
};

void run_analyze(const AnalyzeOptions& o) {
  const Material mat = material_from_option(o.material_file);
  const Sample sample = read_sample(o.file, o.frame >= 0 ? std::optional<long>(o.frame) : std::nullopt);
  const nlohmann::json report = structure_report(sample, analyze_structure(sample, mat));
  if (o.json) std::cout << report.dump() << "\n";
  else print_structure(report);
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* cmd = app.add_subcommand("analyze", "Structure of a sample or trajectory frame (HDF5, H5MD)");
  cmd->add_option("file", o->file, "Sample or trajectory file")->required();
  cmd->add_option("--frame", o->frame, "Frame to analyse (default: the last)")->check(non_negative_whole_number);
  cmd->add_option("--material", o->material_file, "Material file (TOML with units); default: silicate");
  cmd->add_flag("--json", o->json, "Print as one JSON object");
  cmd->callback([o] { run_analyze(*o); });
}

}  // namespace dustagg::app
