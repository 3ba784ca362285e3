// The subcommands of the dustagg tool; each registers its options and its callback.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include <filesystem>

#include "erosion/sweep.hpp"
#include "experiments/pair_collision.hpp"
#include "physics/material.hpp"

namespace dustagg::app {

void add_info_command(CLI::App& app);
void add_pair_command(CLI::App& app);
void add_generate_command(CLI::App& app);
void add_analyze_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_erode_command(CLI::App& app);
void add_plot_command(CLI::App& app);

// Engines this build can run, fastest last; and a factory for one of them by name.
std::vector<std::string> available_backends();
EngineFactory engine_factory(const std::string& backend);

// The whole text of a file; throws naming the file when it cannot be read.
std::string file_text(const std::filesystem::path& path);

// The sweep of a `dustagg erode` output (or staging) directory: its copy DIR/sweep.toml, with relative
// paths resolved against the original sweep's directory, and the backend (both from DIR/sweep_info.json).
// Without read_targets the target files are not read (see load_sweep).
struct SweepOutput {
  Sweep sweep;
  std::string backend;
};
SweepOutput sweep_of_output(const std::filesystem::path& dir, bool read_targets = true);

// The built-in silicate, or a material file given with --material.
Material material_from_option(const std::string& path_or_empty);

}  // namespace dustagg::app
