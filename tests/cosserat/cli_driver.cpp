// Stand-in for apps/main.cpp with only `gouge cosserat`, so that the command can be tested on a
// branch where the DEM sub-commands (and so the `gouge` binary) are not available.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "apps/commands.h"
#include "dem/scene_error.h"

int main(int argc, char** argv) {
  CLI::App app{"gouge (cosserat only)"};
  app.require_subcommand(1);
  gouge::apps::AddCosseratCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  } catch (const gouge::SceneError& e) {
    std::fprintf(stderr, "gouge: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gouge: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
