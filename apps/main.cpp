// Entry point of the `gouge` command line. Scene and input errors leave with exit code 2, and so does a
// run whose scene blew up in time (dem::RunFailure): the exit codes are listed in PrintMarkdown
// (apps/help_command.cpp, docs/reference/cli.md).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "apps/commands.h"
#include "common/input_error.h"
#include "dem/run_failure.h"

int main(int argc, char** argv) {
  CLI::App app{"gouge: sheared granular layers, DEM and Cosserat side by side"};
  app.set_version_flag("--version", GOUGE_VERSION);
  app.require_subcommand(1);
  gouge::apps::AddRunCommand(app);
  gouge::apps::AddCheckCommand(app);
  gouge::apps::AddKeysCommand(app);
  gouge::apps::AddBenchCommand(app);
  gouge::apps::AddCompareCommand(app);
  gouge::apps::AddCosseratCommand(app);
  gouge::apps::AddRenderCommand(app);
  gouge::apps::AddHomogenizeCommand(app);
  gouge::apps::AddPipelineCommand(app);
  gouge::apps::AddStudyCommand(app);
  gouge::apps::AddSteadyCommand(app);
  gouge::apps::AddHelpCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a sub-command's own exit code (homogenize: 1 = a check failed)
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // one line, as every input error (CLI11's own adds a second "Run with --help" line)
    std::fprintf(stderr, "gouge: command line: %s; allowed: see gouge --help\n", e.what());
    return 2;
  } catch (const gouge::InputError& e) {
    std::fprintf(stderr, "gouge: %s\n", e.what());
    return 2;
  } catch (const gouge::dem::RunFailure& e) {
    std::fprintf(stderr, "gouge: the run failed: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gouge: error: %s\n", e.what());
    return 1;
  }
  return gouge::apps::ExitCode();
}

namespace gouge::apps {
namespace {
int g_exit_code = 0;
}  // namespace
void SetExitCode(int code) { g_exit_code = code; }
int ExitCode() { return g_exit_code; }
}  // namespace gouge::apps
