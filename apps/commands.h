// The sub-commands of the `gouge` binary. Each lives in its own file and adds itself to the CLI.
#pragma once

#include <CLI/CLI.hpp>

namespace gouge::apps {

/// Adds `gouge run` (DEM shear cell from a scene file).
void AddRunCommand(CLI::App& app);
/// Adds `gouge check` (validate a scene, print derived numbers and a wall-time estimate).
void AddCheckCommand(CLI::App& app);
/// Adds `gouge keys` (the scene schema).
void AddKeysCommand(CLI::App& app);
/// Adds `gouge bench throughput` (timed shear steps after compaction).
void AddBenchCommand(CLI::App& app);
/// Adds `gouge bench accuracy` under `gouge bench` (apps/bench_accuracy_command.cpp).
void AddBenchAccuracyCommand(CLI::App& bench);
/// Adds `gouge compare` (DEM and Cosserat layer side by side).
void AddCompareCommand(CLI::App& app);
void AddCosseratCommand(CLI::App& app);  ///< Adds `gouge cosserat` (1D Cosserat layer, PETSc).
/// Adds `gouge render` (a PNG of a run's grains coloured by a field, through VTK offscreen).
void AddRenderCommand(CLI::App& app);

/// The exit code main() returns after a command that completed without exception (default 0).
void SetExitCode(int code);
int ExitCode();
/// Adds `gouge pipeline` (DEM run, homogenize, Cosserat layer, comparison and report.md in one command).
void AddPipelineCommand(CLI::App& app);
/// Adds `gouge homogenize` (profiles, steady state, dissipation, band, checks, params.json from run folders).
void AddHomogenizeCommand(CLI::App& app);
/// Adds `gouge help` (every command and option, as text or as the Markdown page docs/reference/cli.md).
void AddHelpCommand(CLI::App& app);
/// Adds `gouge steady` (the steady value of a column of any CSV table, gouge's one definition).
void AddSteadyCommand(CLI::App& app);
/// Adds `gouge study` (parameter studies over MPI ranks, resumable, aggregated and plotted).
void AddStudyCommand(CLI::App& app);

}  // namespace gouge::apps
