// Subcommands of the manipcd tool. Each registers its options and a callback on the app.
#pragma once

#include <CLI/CLI.hpp>

namespace manipcd::sim {

void addCheckCommand(CLI::App& app);
void addInfoCommand(CLI::App& app);
void addRunCommand(CLI::App& app);
void addValidateCommand(CLI::App& app);
void addBenchCommand(CLI::App& app);
void addPlanCommand(CLI::App& app);

/// Thrown by a subcommand that finished its work but must end with a non-zero status (e.g.
/// validate finding a certified false negative); main() prints nothing more and returns code.
struct ExitStatus {
  int code = 1;
};

}  // namespace manipcd::sim
