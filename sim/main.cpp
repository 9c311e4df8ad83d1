// manipcd: collision detection for robotic manipulators.
#include <cstdio>
#include <exception>

#include "manipcd/core/error.h"
#include "sim/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"manipcd: fast, checkable collision detection for robotic manipulators", "manipcd"};
  app.require_subcommand(0, 1);
  manipcd::sim::addCheckCommand(app);
  manipcd::sim::addInfoCommand(app);
  manipcd::sim::addRunCommand(app);
  manipcd::sim::addValidateCommand(app);
  manipcd::sim::addBenchCommand(app);
  manipcd::sim::addPlanCommand(app);
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::fputs(app.help().c_str(), stdout);
      return 0;
    }
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const manipcd::sim::ExitStatus& e) {
    return e.code;
  } catch (const manipcd::Error& e) {
    std::fprintf(stderr, "manipcd: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "manipcd: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
