// The run's watchdog (docs/theory/time-integration.md, "The watchdog"): the spin_ratio and watchdog columns, flags in the log and the time
// series, guards.stop_on_guard stopping with a restart and a message saying what to change, and a
// non-finite state always stopping with the last finite state saved.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/restart.h"
#include "dem/run.h"
#include "dem/run_failure.h"
#include "dem/timeseries.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

std::string Tiny(const std::string& from = "", const std::string& to = "") {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  if (!from.empty()) {
    const auto pos = text.find(from);
    if (pos == std::string::npos) throw std::logic_error("not in tiny.toml: " + from);
    text.replace(pos, from.size(), to);
  }
  return text;
}

// columns of timeseries.csv by name
std::map<std::string, std::vector<double>> ReadCsv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream h(line);
  for (std::string n; std::getline(h, n, ',');) names.push_back(n);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::size_t k = 0;
    for (std::string v; std::getline(r, v, ',') && k < names.size(); ++k) cols[names[k]].push_back(std::stod(v));
  }
  return cols;
}

struct RunResult {
  fs::path dir;
  RunSummary summary;
  std::map<std::string, std::vector<double>> cols;
};

RunResult Go(const std::string& name, const std::string& text, std::int64_t shear_steps = 1500) {
  RunResult r;
  r.dir = fs::temp_directory_path() / ("gouge_watchdog_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(r.dir);
  const Scene scene = ParseSceneText(text, name + ".toml");
  RunOptions o;
  o.out_dir = r.dir.string();
  o.progress = false;
  o.handle_signals = false;
  o.max_shear_stage_steps = shear_steps;
  r.summary = RunScene(scene, o);
  r.cols = ReadCsv(r.dir / "timeseries.csv");
  return r;
}

TEST(Watchdog, HealthyRunHasNoFlagsAndSpinRatioNearOne) {
  const RunResult r = Go("healthy", Tiny());
  ASSERT_FALSE(r.cols.at("watchdog").empty());
  for (double w : r.cols.at("watchdog")) EXPECT_EQ(w, 0.0);
  EXPECT_EQ(r.summary.guard_rows, 0);
  EXPECT_TRUE(r.summary.guard_stop.empty());
  double max_ratio = 0.0;
  for (double s : r.cols.at("spin_ratio")) {
    EXPECT_TRUE(std::isfinite(s));
    max_ratio = std::max(max_ratio, s);
  }
  RecordProperty("max_spin_ratio", std::to_string(max_ratio));
  EXPECT_GT(max_ratio, 0.0);
  EXPECT_LT(max_ratio, 10.0);
  EXPECT_NE(FormatSummary(ParseSceneText(Tiny(), "t.toml"), r.summary).find("watchdog: no flags"), std::string::npos);
  fs::remove_all(r.dir);
}

TEST(Watchdog, ATrippedGuardIsFlaggedAndTheRunGoesOn) {
  // a threshold every healthy row exceeds: flagged, not forbidden
  const RunResult r = Go("flagged", Tiny("[output]", "[guards]\nmax_spin_ratio = 1e-9\n\n[output]"));
  int flagged = 0;
  for (double w : r.cols.at("watchdog")) flagged += (static_cast<int>(w) & kGuardSpin) ? 1 : 0;
  EXPECT_GT(flagged, 0);
  EXPECT_EQ(r.summary.guard_rows, flagged);
  EXPECT_FALSE(r.summary.stopped);
  ASSERT_EQ(r.summary.stages.size(), 2u) << "both stages ran";
  const std::string text = FormatSummary(ParseSceneText(Tiny(), "t.toml"), r.summary);
  EXPECT_NE(text.find("WARNING: watchdog flagged"), std::string::npos) << text;
  fs::remove_all(r.dir);
}

TEST(Watchdog, StopOnGuardWritesARestartAndSaysWhatToChange) {
  const RunResult r = Go("stop", Tiny("[output]", "[guards]\nmax_energy_drift = 1e-12\nstop_on_guard = true\n\n[output]"));
  EXPECT_TRUE(r.summary.stopped);
  EXPECT_NE(r.summary.guard_stop.find("guards.max_energy_drift"), std::string::npos) << r.summary.guard_stop;
  EXPECT_NE(r.summary.guard_stop.find("lower time.dt"), std::string::npos) << r.summary.guard_stop;
  EXPECT_TRUE(fs::exists(r.summary.stop_restart));
  // the stop came at the first flagged row, which is the last row written
  ASSERT_FALSE(r.cols.at("watchdog").empty());
  EXPECT_NE(r.cols.at("watchdog").back(), 0.0);
  for (std::size_t k = 0; k + 1 < r.cols.at("watchdog").size(); ++k) EXPECT_EQ(r.cols.at("watchdog")[k], 0.0);
  // the restart holds the state of that row
  EngineState s;
  RunProgress p;
  std::ifstream in(r.dir / "scene.toml");
  std::stringstream t;
  t << in.rdbuf();
  ReadRestart(r.summary.stop_restart, HashText(t.str()), s, p);
  EXPECT_EQ(static_cast<double>(s.step), r.cols.at("step").back());
  fs::remove_all(r.dir);
}

TEST(Watchdog, NonFiniteStateStopsWithTheLastFiniteStateSaved) {
  // above the Rayleigh step: the contacts blow up after a few output rows
  std::string text = Tiny("dt_rayleigh_fraction = 0.2", "dt_rayleigh_fraction = 1.6\nallow_unstable = true");
  text.replace(text.find("compress_every_steps = 500"), 26, "compress_every_steps = 20");
  const fs::path dir = fs::temp_directory_path() / ("gouge_watchdog_" + std::to_string(::getpid()) + "_nan");
  fs::remove_all(dir);
  const Scene bad = ParseSceneText(text, "nan.toml");
  RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  o.handle_signals = false;
  try {
    RunScene(bad, o);
    FAIL() << "a run at 1.6 Rayleigh steps did not stop";
  } catch (const RunFailure& e) {  // gouge run: exit code 2
    const std::string what = e.what();
    EXPECT_NE(what.find("lower time.dt"), std::string::npos) << what;
    EXPECT_TRUE(fs::exists(dir / "restart" / "failed.restart"));
    EXPECT_NE(what.find("the last good output row"), std::string::npos) << what;
    RecordProperty("message", what);
    // the saved state is that row's: finite, and earlier than the step named in the message
    EngineState s;
    RunProgress p;
    std::ifstream in(dir / "scene.toml");
    std::stringstream t;
    t << in.rdbuf();
    ReadRestart((dir / "restart" / "failed.restart").string(), HashText(t.str()), s, p);
    EXPECT_TRUE(s.particles.v.allFinite() && s.particles.x.allFinite());
    EXPECT_LT(s.step, std::stoll(what.substr(5)));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gouge::dem
