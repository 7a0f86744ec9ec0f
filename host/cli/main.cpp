// stereograsp — the host command: one binary, subcommands like git.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "command.hpp"

namespace sg::cli {
namespace {
std::vector<std::pair<std::string, AddCommand>>& registry() {
  static std::vector<std::pair<std::string, AddCommand>> r;
  return r;
}
}  // namespace

CommandRegistrar::CommandRegistrar(const char* name, AddCommand add) {
  registry().emplace_back(name, add);
}
}  // namespace sg::cli

int main(int argc, char** argv) {
  CLI::App app{"stereograsp — vision-guided grasping cell (host side)", "stereograsp"};
  app.set_version_flag("--version", std::string("stereograsp ") + SG_VERSION);
  app.require_subcommand(1);
  // Options of a command are accepted after its subcommand too (`arm --port P status --json`),
  // as git, cmake and docker do: every subcommand created below inherits this.
  app.fallthrough();
  auto& reg = sg::cli::registry();
  std::sort(reg.begin(), reg.end());
  for (auto& [name, add] : reg) add(app);
  // Set after the subcommands exist, so that they do not inherit it.
  app.footer(
      "`stereograsp <subcommand> --help` documents each. Every subcommand prints JSON with\n"
      "--json; options are accepted after a subcommand too (arm --port P status --json).");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const sg::cli::Failure& f) {
    std::fprintf(
        stderr, "stereograsp %s: %s\n",
        app.get_subcommands().empty() ? "" : app.get_subcommands().front()->get_name().c_str(),
        f.what());
    return f.status();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stereograsp: %s\n", e.what());
    return 1;
  }
  return 0;
}
