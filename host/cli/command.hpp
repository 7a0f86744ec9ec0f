// Subcommand registry of the `stereograsp` command.
//
// Each subcommand lives in its own cmd_<name>.cpp and registers itself at static-init time:
//
//   static void add_fk(CLI::App& app) { auto* c = app.add_subcommand("fk", "..."); ... }
//   SG_CLI_COMMAND(fk, add_fk);
//
// A subcommand reports failure by throwing sg::cli::Failure (message printed as one line,
// "stereograsp <cmd>: <what>", exit status given); main turns it into the exit code.
#pragma once

#include <CLI/CLI.hpp>

#include <stdexcept>
#include <string>

namespace sg::cli {

using AddCommand = void (*)(CLI::App& app);

struct CommandRegistrar {
  CommandRegistrar(const char* name, AddCommand add);
};

// Thrown by a subcommand's callback: a one-line message and the process exit status.
class Failure : public std::runtime_error {
 public:
  explicit Failure(const std::string& what, int status = 1)
      : std::runtime_error(what), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

}  // namespace sg::cli

#define SG_CLI_COMMAND(name, fn) \
  static const ::sg::cli::CommandRegistrar sg_cli_registrar_##name(#name, fn)
