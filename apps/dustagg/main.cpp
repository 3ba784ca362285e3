// dustagg: simulations of collisions between dust aggregates.
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dustagg: collisions of adhesive dust aggregates (JKR contacts, rolling, sliding, twisting)"};
  app.set_version_flag("--version", std::string("dustagg ") + dustagg::version_string);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every option's default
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
