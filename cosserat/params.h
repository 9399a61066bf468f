// Inputs of `gouge cosserat`: params.json (docs/reference/params-json.md, each entry with value,
// standard error, unit, window) and solver settings (TOML file and command line), resolved into a
// LayerSetup. Every problem is a gouge::InputError naming file, key, value and allowed range.
#pragma once

#include <map>
#include <span>
#include <string>
#include <vector>

#include "common/key_schema.h"
#include "cosserat/layer_1d.h"
#include "cosserat/run.h"

namespace gouge::cosserat {

/// One params.json entry.
struct ParamEntry {
  double value = 0;    ///< in `unit`
  double stderr_ = 0;  ///< standard error, same unit (0 if absent)
  std::string unit;    ///< as written
};

/// The parameter record, validated.
struct ParamsFile {
  std::string source;                        ///< path it came from
  std::map<std::string, ParamEntry> entries; ///< every known key present in the file
  /// Value of a key (must be present).
  double Get(const std::string& key) const { return entries.at(key).value; }
  /// Value of a key or a default.
  double Get(const std::string& key, double fallback) const {
    auto it = entries.find(key);
    return it == entries.end() ? fallback : it->second.value;
  }
  bool Has(const std::string& key) const { return entries.count(key) > 0; }
};

/// The params.json entries the layer reads, with unit and allowed range (common/key_schema.h).
std::span<const KeyDecl> ParamsJsonKeys();
/// The solver-settings keys ([mesh], [loading], ...), and those of one [[loading.stage]] entry.
std::span<const KeyDecl> SolverSettingsKeys();
std::span<const KeyDecl> SolverStageKeys();

/// Reads and validates params.json; unknown keys are reported in `warnings`.
ParamsFile LoadParams(const std::string& path, std::vector<std::string>* warnings);

/// Solver settings (TOML sections [mesh], [loading], [material], [boundary], [imperfection], [solver],
/// [output]; see docs/reference/cosserat-solver.md). Negative or zero numbers mean "not set" where noted.
struct SolverSettings {
  std::string source = "defaults";  ///< where they came from
  int cells = 0;                     ///< 0: H0 / (R/4), at least 40
  double strain_max = 0;             ///< one stage to this strain when `stages` is empty, - (0: params strain_stage, else 1)
  double velocity = 0;               ///< plate speed, m/s (0: params V, else 1e-5)
  std::vector<Stage> stages;         ///< explicit velocity stages
  StepControl control;               ///< step size control
  std::vector<double> profiles_at = {0.1, 0.5, 1.0};  ///< strains of profile output, -
  double normal_stress = 0;          ///< overrides params P, Pa (0: from params)
  double height = 0;                 ///< overrides params H0, m (0: from params)
  std::string friction_law = "exponential";  ///< or "linear"
  double mu_hardening = 0;           ///< linear law slope, -
  double mu_floor = 0;               ///< linear law floor, -
  std::string dilatancy_law = "exponential"; ///< or "constant"
  double cohesion = 0;               ///< Pa
  std::string bending = "conventional";       ///< M = 4 G R^2, or "roll": M = M_roll
  std::string mechanisms = "auto";   ///< "single" (= auto) or "two" (sliding and rolling, needs mu_rho)
  bool classical = false;            ///< R = 0 limit (no couple stress)
  std::string rotation = "auto";     ///< auto | locked | follow | free | ratio (both plates)
  double imperfection = 1e-3;        ///< relative mu_peak reduction, -
  double imperfection_y0 = 0.5;      ///< centre as a fraction of H0, -
  double imperfection_width = 0;     ///< standard deviation, m (0: 2 R)
  double rtol = 1e-10;               ///< SNES relative tolerance
  double atol = 0;                   ///< SNES absolute tolerance, Pa (0: 1e-11 P)
  int max_iterations = 30;           ///< Newton iterations per solve
  bool write_hdf5 = true;            ///< cosserat.h5
  bool write_vtk = true;             ///< profiles_*.vtr + profiles.pvd
};

/// Reads a solver TOML file over the defaults; unknown keys are errors (SolverSettingsKeys()).
SolverSettings LoadSolverSettings(const std::string& path);
/// Checks the settings (after command-line overrides) against SolverSettingsKeys().
void ValidateSettings(const SolverSettings& s);
/// Combines the parameter record and the settings into the layer setup and the stages.
LayerSetup MakeSetup(const ParamsFile& params, const SolverSettings& settings, std::vector<Stage>* stages);

}  // namespace gouge::cosserat
