// Subcommands of the manipcd tool. Each registers its options and a callback on the app.
#pragma once

#include <CLI/CLI.hpp>

namespace manipcd::sim {

void addCheckCommand(CLI::App& app);
void addInfoCommand(CLI::App& app);

}  // namespace manipcd::sim
