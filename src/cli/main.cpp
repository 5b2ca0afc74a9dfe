// sievedem: soft-sphere DEM of granular sieving, after Yung (1996), with the Richman–Wang theory.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <exception>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "core/errors.hpp"

namespace {

// The help shows a default only where there is one: not on a required option ("--T FLOAT=0
// REQUIRED"), not an empty list ("--set TEXT=[]"); options whose unset value is a sentinel clear
// it where they are declared (--zone, --r).
void hide_non_defaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options())
    if (o->get_required() || o->get_default_str() == "[]") o->default_str("");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) hide_non_defaults(*sub);
}

}  // namespace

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
  hide_non_defaults(app);
  // No command, or a word that names none where one is needed (sievedem, sievedem theory): say so
  // and list the commands (CLI11 alone answers "A subcommand is required", as if none had been
  // given, and lists none).
  const CLI::App* level = &app;
  std::string path = "sievedem";
  for (int i = 1; level; ++i) {
    const std::vector<const CLI::App*> subs = level->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty() || (i < argc && argv[i][0] == '-')) break;  // a leaf, or an option: CLI11's
    std::string names;
    const CLI::App* next = nullptr;
    for (const CLI::App* sub : subs) {
      if (i < argc && sub->get_name() == argv[i]) next = sub;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!next) {
      if (i < argc)
        fmt::print(stderr, "error: '{}' is not a {} command; the commands: {} ({} --help)\n", argv[i], path, names, path);
      else
        fmt::print(stderr, "error: {} needs a command: {} ({} --help)\n", path, names, path);
      return sievedem::cli::kExitBadInput;
    }
    level = next;
    path += " " + next->get_name();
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
