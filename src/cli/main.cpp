// sievedem: soft-sphere DEM of granular sieving, after Yung (1996), with the Richman–Wang theory.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <exception>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "core/errors.hpp"

int main(int argc, char** argv) {
  sievedem::cli::set_command_line(std::vector<std::string>(argv, argv + argc));
  CLI::App app{"sievedem: soft-sphere DEM of spheres on a vibrating sieve mesh, and the theory it is compared with"};
  app.require_subcommand(1);
  // Every option's help shows its default (-j, --progress, ...); set before the commands add them.
  app.option_defaults()->always_capture_default();
  sievedem::cli::register_run_commands(app);
  sievedem::cli::register_theory_command(app);
  sievedem::cli::register_compare_command(app);
  sievedem::cli::register_sweep_command(app);
  app.set_version_flag("--version", fmt::format("sievedem {}", SIEVEDEM_VERSION));
  // A first word that names no command: say so and list the commands (CLI11 alone answers "A
  // subcommand is required", as if none had been given).
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
      known = known || sub->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      fmt::print(stderr, "error: '{}' is not a sievedem command; the commands: {} (sievedem --help)\n", argv[1], names);
      return sievedem::cli::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : sievedem::cli::kExitBadInput;
  } catch (const sievedem::SceneError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return sievedem::cli::kExitBadInput;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return sievedem::cli::kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return sievedem::cli::kExitFailure;
  }
  return 0;
}
