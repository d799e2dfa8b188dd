// crushbench: one program, one subcommand per task (grain, run, contact-check, fclib-solve, validate, ...).
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <memory>

#include "app/command.h"

namespace crush::app {

static std::vector<CommandSpec>& registry() {
  static std::vector<CommandSpec> commands;
  return commands;
}

bool register_command(CommandSpec spec) {
  registry().push_back(std::move(spec));
  return true;
}

const std::vector<CommandSpec>& registered_commands() { return registry(); }

}  // namespace crush::app

int main(int argc, char** argv) {
  using namespace crush::app;
  CLI::App app{"crushbench: a validation and benchmark testbed for crushing granular matter (NSCD, breakable polyhedra)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(CRUSHBENCH_VERSION));

  // Subcommands in name order, so --help reads the same whatever the static-initialisation order.
  std::map<std::string, const CommandSpec*> by_name;
  for (const auto& spec : registered_commands()) by_name[spec.name] = &spec;
  std::map<CLI::App*, std::function<int()>> runners;
  for (const auto& [name, spec] : by_name) {
    CLI::App* sub = app.add_subcommand(name, spec->description);
    runners[sub] = spec->setup(*sub);
  }

  if (argc > 1 && argv[1][0] != '-' && by_name.count(argv[1]) == 0) {
    std::string known;
    for (const auto& kv : by_name) known += (known.empty() ? "" : ", ") + kv.first;
    std::cerr << "crushbench: error: unknown command '" << argv[1] << "' (commands: " << known << ")\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string where = "crushbench";
    for (CLI::App* sub : app.get_subcommands()) where += " " + sub->get_name();
    std::cerr << where << ": error: " << e.what() << " (see --help)\n";
    return kExitUsage;
  }

  for (CLI::App* sub : app.get_subcommands()) {
    try {
      return runners.at(sub)();
    } catch (const UsageError& e) {
      std::cerr << "crushbench " << sub->get_name() << ": error: " << e.what() << "\n";
      return kExitUsage;
    } catch (const std::exception& e) {
      std::cerr << "crushbench " << sub->get_name() << ": internal error: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  return kExitUsage;
}
