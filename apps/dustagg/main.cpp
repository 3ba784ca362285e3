// dustagg: simulations of collisions between dust aggregates.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "commands.hpp"
#include "kokkos/kokkos_engines.hpp"
#include "version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dustagg: collisions of adhesive dust aggregates (JKR contacts, rolling, sliding, twisting)"};
  app.set_version_flag("--version", std::string("dustagg ") + dustagg::version_string);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every option's default
  // Kokkos starts with the first Kokkos engine and is finalised when main returns.
  dustagg::KokkosSession kokkos;
  dustagg::KokkosSettings kokkos_settings;
  app.fallthrough();  // --threads and --device may also follow the command
  app.add_option("--threads", kokkos_settings.threads,
                 "Host threads of kokkos-openmp, in this process and in the workers of erode --jobs (default: OMP_NUM_THREADS, "
                 "else Kokkos's choice)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--device", kokkos_settings.device, "GPU of kokkos-cuda or kokkos-hip, by index among those visible (default: the first)")
      ->check(CLI::Range(0, 1023));
  app.parse_complete_callback([&] {
    kokkos.configure(kokkos_settings);
    // Workers (erode --jobs) and Slurm tasks take their thread count from the environment.
    if (kokkos_settings.threads > 0) setenv("OMP_NUM_THREADS", std::to_string(kokkos_settings.threads).c_str(), 1);
  });
  dustagg::app::add_info_command(app);
  dustagg::app::add_pair_command(app);
  dustagg::app::add_generate_command(app);
  dustagg::app::add_analyze_command(app);
  dustagg::app::add_render_command(app);
  dustagg::app::add_export_command(app);
  dustagg::app::add_run_command(app);
  dustagg::app::add_erode_command(app);
  dustagg::app::add_plot_command(app);
  try {
    // CLI11 reports a mistyped command only as "a subcommand is required"; name it instead.
    if (argc > 1 && argv[1][0] != '-') {
      std::string commands;
      bool known = false;
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
        commands += (commands.empty() ? "" : ", ") + sub->get_name();
        known = known || sub->get_name() == argv[1];
      }
      if (!known) {
        std::fprintf(stderr, "dustagg: error: unknown command '%s' (commands: %s)\n", argv[1], commands.c_str());
        return 2;
      }
    }
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "dustagg: error: %s (see dustagg --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dustagg: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
