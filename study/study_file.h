// Study files (data/studies/*.toml): a base scene, the axes to sweep, the seeds, named sets.
//
//   [study]
//   name = "micro"
//   base = "../scenes/tiny.toml"        # relative to the study file
//   seeds = [1, 2]                      # scene.seed of each repeat (default: the base scene's seed)
//   homogenize = true                   # gouge homogenize on every finished run (default true)
//
//   [overrides]                         # scene keys set in every run (overrides.h: addressing)
//   "stages.1.strain" = 0.2
//
//   [[axes]]                            # axes of the one implicit set, when there is no [[sets]]
//   label = "mu_r"                      # column name in results.csv and in run ids
//   key = "material.rolling_friction"   # any scene key, incl. "stages.K.KEY"
//   values = [0.0, 0.5]
//
//   [[sets]]                            # or several named sets, each its own Cartesian product
//   name = "psd"
//   seeds = [1, 2, 3]                   # optional, else [study] seeds
//   overrides = { "stages.0.normal_stress_mpa" = 10.0 }
//   [[sets.axes]]
//   label = "psd"                       # an axis of named points, each setting several keys
//   points = [ { name = "D2.6", "particles.radii_mm" = [0.2, 0.1], "particles.mass_fractions" = [0.3, 0.7] } ]
//
// Every run is one point of its set's product times one seed; runs whose resolved scenes coincide
// (e.g. every eta_r at mu_r = 0, where the rolling dashpot is off with the spring) share one run folder.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "study/executor.h"
#include "study/overrides.h"

namespace gouge::study {

struct AxisPoint {
  std::string name;                 ///< as it appears in ids and tables
  std::vector<Override> overrides;  ///< what the point sets
  bool numeric = false;             ///< a single numeric value (plots use it as x)
  double value = 0.0;
};

struct Axis {
  std::string label;
  std::vector<std::string> keys;    ///< the keys its points set
  std::vector<AxisPoint> points;
};

struct ParameterSet {
  std::string name;
  std::vector<Override> overrides;
  std::vector<Axis> axes;
  std::vector<std::int64_t> seeds;
};

struct Study {
  std::string source;     ///< the study file
  std::string name;
  std::string description;
  std::string base_path;  ///< resolved path of the base scene
  std::string base_text;
  bool homogenize = true;
  std::vector<ParameterSet> sets;
};

/// One run of the study.
struct StudyRun {
  std::size_t set = 0;               ///< index into Study::sets
  std::vector<std::size_t> point;    ///< the point on each axis of the set
  std::int64_t seed = 0;
  std::size_t job = 0;               ///< index into StudyPlan::jobs (shared when scenes coincide)
};

struct StudyPlan {
  std::vector<StudyRun> runs;
  std::vector<RunJob> jobs;
};

/// Reads and validates a study file (and its base scene, and every run's scene). Throws InputError
/// naming the file and the key for any problem; nothing is written.
Study ParseStudyFile(const std::string& path);

/// The runs and jobs of the study with run folders under out_dir/runs/.
StudyPlan MakePlan(const Study& study, const std::string& out_dir);

}  // namespace gouge::study
