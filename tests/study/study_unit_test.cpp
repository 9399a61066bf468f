// study/: overrides, study files (and their errors), aggregation against hand-computed numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/timeseries.h"
#include "study/aggregate.h"
#include "study/overrides.h"
#include "study/study_file.h"

namespace fs = std::filesystem;
using gouge::InputError;
namespace st = gouge::study;

namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kTiny = std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml";

gouge::dem::Scene Apply(const std::vector<st::Override>& o) {
  return gouge::dem::ParseSceneText(st::ApplyOverrides(ReadText(kTiny), kTiny, o), "test");
}

// The InputError's key, or "" if f does not throw one.
template <class F>
std::string ErrorKey(F f, std::string* source = nullptr) {
  try {
    f();
  } catch (const InputError& e) {
    if (source) *source = e.source();
    return e.key();
  }
  return "";
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gouge_study_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(StudyOverrides, SetsKeysOfTablesAndStagesWithUnitSpellings) {
  const auto s = Apply({{"material.friction", toml::value(0.3)},
                        {"box.lx_mm", toml::value(3.0)},
                        {"stages.1.velocity_um_per_s", toml::value(300.0)},
                        {"stages.0.normal_stress_mpa", toml::value(1.0)}});
  EXPECT_DOUBLE_EQ(s.material.friction, 0.3);
  EXPECT_DOUBLE_EQ(s.lx, 3.0e-3);
  EXPECT_DOUBLE_EQ(s.stages[1].velocity, 300e-6);  // replaced tiny's velocity_mm_per_s
  EXPECT_DOUBLE_EQ(s.stages[0].normal_stress, 1e6);
  EXPECT_DOUBLE_EQ(s.stages[1].normal_stress, 1e6);  // shear stages inherit it
  // the SI spelling replaces the unit-suffixed one of the base scene
  EXPECT_DOUBLE_EQ(Apply({{"box.lx", toml::value(0.005)}}).lx, 0.005);
}

TEST(StudyOverrides, ZeroSwitchesTheEffectOffAndRemovesItsKeys) {
  const auto off = Apply({{"material.rolling_friction", toml::value(0.0)}});
  EXPECT_FALSE(off.effects.rolling_resistance);
  EXPECT_FALSE(off.effects.rolling_damping);  // the dashpot goes with the spring
  const auto damp_off = Apply({{"material.rolling_damping", toml::value(0)}});
  EXPECT_TRUE(damp_off.effects.rolling_resistance);
  EXPECT_FALSE(damp_off.effects.rolling_damping);
  EXPECT_DOUBLE_EQ(damp_off.material.rolling_friction, 0.5);
  // order does not matter: eta_r given after mu_r = 0 is still off
  const auto both = Apply({{"material.rolling_friction", toml::value(0.0)}, {"material.rolling_damping", toml::value(0.5)}});
  EXPECT_FALSE(both.effects.rolling_damping);
  // and a nonzero value switches an effect back on
  const auto on = Apply({{"material.rolling_damping", toml::value(0.0)}, {"material.rolling_damping", toml::value(0.25)}});
  EXPECT_TRUE(on.effects.rolling_damping);
  EXPECT_DOUBLE_EQ(on.material.rolling_damping, 0.25);
}

TEST(StudyOverrides, BadKeysAndValuesNameTheKey) {
  const std::string base = ReadText(kTiny);
  std::string source;
  EXPECT_EQ(ErrorKey([&] { st::ApplyOverrides(base, kTiny, {{"material.stiffness", toml::value(1.0)}}, "s.toml"); }, &source),
            "material.stiffness");
  EXPECT_EQ(source, "s.toml");
  EXPECT_EQ(ErrorKey([&] { st::ApplyOverrides(base, kTiny, {{"stages.2.strain", toml::value(1.0)}}, "s.toml"); }),
            "stages.2.strain");
  EXPECT_EQ(ErrorKey([&] { st::ApplyOverrides(base, kTiny, {{"stages.one.strain", toml::value(1.0)}}, "s.toml"); }),
            "stages.one.strain");
  EXPECT_EQ(ErrorKey([&] { st::ApplyOverrides(base, kTiny, {{"friction", toml::value(1.0)}}, "s.toml"); }), "friction");
  // a value out of range: the scene parser's error, naming the key
  EXPECT_EQ(ErrorKey([&] { st::ApplyOverrides(base, kTiny, {{"material.friction", toml::value(-1.0)}}, "s.toml"); }),
            "material.friction");
  EXPECT_EQ(ErrorKey([&] { st::ApplyOverrides(base, kTiny, {{"plates.roughness", toml::value("wavy")}}, "s.toml"); }),
            "plates.roughness");
}

TEST(StudyFile, MicroHasTwelveRunsInTenFolders) {
  const st::Study s = st::ParseStudyFile(std::string(GOUGE_SOURCE_DIR) + "/data/studies/micro.toml");
  ASSERT_EQ(s.sets.size(), 1u);
  ASSERT_EQ(s.sets[0].axes.size(), 2u);
  const st::StudyPlan plan = st::MakePlan(s, "out");
  EXPECT_EQ(plan.runs.size(), 12u);
  EXPECT_EQ(plan.jobs.size(), 10u);  // at mu_r = 0 both eta_r are one scene
  EXPECT_EQ(plan.jobs[0].id, "mu_r=0_eta_r=0_seed=1");
  EXPECT_EQ(plan.jobs[0].dir, "out/runs/mu_r=0_eta_r=0_seed=1");
  // mu_r = 0, eta_r = 0.5, seed 1 shares the folder of mu_r = 0, eta_r = 0, seed 1
  EXPECT_EQ(plan.runs[2].job, plan.runs[0].job);
  EXPECT_NE(plan.runs[1].job, plan.runs[0].job);  // seed 2
  const auto scene = gouge::dem::ParseSceneText(plan.jobs.back().scene_text, "x");
  EXPECT_DOUBLE_EQ(scene.material.rolling_friction, 0.5);
  EXPECT_DOUBLE_EQ(scene.material.rolling_damping, 0.5);
  EXPECT_EQ(scene.seed, 2u);
}

TEST(StudyFile, ShippedStudiesParse) {
  for (const char* f : {"micro.toml", "paper-quick.toml", "paper.toml"}) {
    SCOPED_TRACE(f);
    const st::Study s = st::ParseStudyFile(std::string(GOUGE_SOURCE_DIR) + "/data/studies/" + f);
    EXPECT_FALSE(st::MakePlan(s, "out").jobs.empty());
  }
}

TEST(StudyFile, ErrorsNameFileAndKey) {
  const fs::path d = TempDir("errors");
  auto check = [&](const std::string& body, const std::string& key) {
    const fs::path f = d / "s.toml";
    std::ofstream(f) << "[study]\nbase = \"" << kTiny << "\"\n" << body;
    std::string source;
    EXPECT_EQ(ErrorKey([&] { st::ParseStudyFile(f.string()); }, &source), key) << body;
    EXPECT_NE(source.find(f.string()), std::string::npos) << source;
  };
  check("seeds = [1, 1]\n", "study.seeds");
  check("bogus = 1\n", "study.bogus");
  check("[[axes]]\nlabel = \"a\"\nkey = \"material.frictoin\"\nvalues = [0.1]\n", "material.frictoin");
  check("[[axes]]\nlabel = \"a\"\nkey = \"material.friction\"\nvalues = []\n", "axes[0].values");
  check("[[axes]]\nlabel = \"a\"\nkey = \"material.friction\"\n", "axes[0].values");
  check("[[axes]]\nlabel = \"a\"\nkey = \"material.friction\"\nvalues = [0.5, 50.0]\n", "material.friction");
  check("[[axes]]\nlabel = \"a\"\nkey = \"stages.7.strain\"\nvalues = [0.5]\n", "stages.7.strain");
  check("[overrides]\n\"scene.seed\" = 3\n", "overrides.\"scene.seed\"");
  check("[[sets]]\nname = \"x\"\n[[sets]]\nname = \"x\"\n", "sets[1].name");
  check("[[axes]]\nlabel = \"a\"\npoints = [{ name = \"p\", \"box.lz_mm\" = \"wide\" }]\n", "box.lz_mm");
  std::string source;
  EXPECT_EQ(ErrorKey([&] { st::ParseStudyFile((d / "missing.toml").string()); }, &source), "");
  std::ofstream(d / "nobase.toml") << "[study]\nbase = \"no/such/scene.toml\"\n";
  EXPECT_EQ(ErrorKey([&] { st::ParseStudyFile((d / "nobase.toml").string()); }), "study.base");
  fs::remove_all(d);
}

TEST(StudyAggregate, EnsembleMeanAndStandardError) {
  // three seeds 0.50, 0.60, 0.70: mean 0.60; s^2 = (0.01 + 0 + 0.01) / 2 = 0.01, SE = 0.1 / sqrt(3)
  const st::EnsembleValue e = st::Ensemble({0.5, 0.6, 0.7}, 99.0);
  EXPECT_NEAR(e.mean, 0.6, 1e-15);
  EXPECT_NEAR(e.se, 0.1 / std::sqrt(3.0), 1e-15);
  EXPECT_EQ(e.n, 3);
  // a NaN (a run without the number) is left out: 0.4 and 0.8 -> mean 0.6, s = 0.2828, SE = 0.2
  const st::EnsembleValue f = st::Ensemble({0.4, std::nan(""), 0.8}, 99.0);
  EXPECT_NEAR(f.mean, 0.6, 1e-15);
  EXPECT_NEAR(f.se, 0.2, 1e-15);
  EXPECT_EQ(f.n, 2);
  // one seed: the run's own SE
  const st::EnsembleValue g = st::Ensemble({0.55}, 0.01);
  EXPECT_DOUBLE_EQ(g.mean, 0.55);
  EXPECT_DOUBLE_EQ(g.se, 0.01);
}

namespace {

// A run folder with hand-made homogenize outputs and a four-row stage-1 time series.
void FakeRun(const fs::path& dir, const std::string& scene_text, double mu, double omega_shift) {
  fs::create_directories(dir);
  std::ofstream(dir / "scene.toml") << scene_text;
  std::ofstream ts(dir / "timeseries.csv");
  for (std::size_t i = 0; i < gouge::dem::kTimeseriesColumns.size(); ++i) {
    ts << (i ? "," : "") << gouge::dem::kTimeseriesColumns[i];
  }
  ts << "\n";
  // rows: (stage, strain, height mm, omega_z_mean, omega_abs_mean, omega_rms, omega_z_abs_mean)
  const double rows[][7] = {{0, 0.0, 3.0, 9, 9, 9, 9},  {1, 0.05, 2.9, 1, 2, 3, 1.5}, {1, 0.10, 2.8, 2, 4, 6, 2.5},
                            {1, 0.15, 2.7, 3, 6, 9, 3.5}, {1, 0.20, 2.6, 4, 8, 12, 4.5}};
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < gouge::dem::kTimeseriesColumns.size(); ++i) {
      const std::string c = gouge::dem::kTimeseriesColumns[i];
      double v = 0.0;
      if (c == "stage") v = r[0];
      if (c == "strain") v = r[1];
      if (c == "height") v = r[2] * 1e-3;
      if (c == "omega_z_mean") v = r[3] + omega_shift;
      if (c == "omega_abs_mean") v = r[4] + omega_shift;
      if (c == "omega_rms") v = r[5] + omega_shift;
      if (c == "omega_z_abs_mean") v = r[6] + omega_shift;
      ts << (i ? "," : "") << v;
    }
    ts << "\n";
  }
  nlohmann::json stage = {{"stage", 1},
                          {"steady", {{"found", true}, {"strain_begin", 0.10}, {"strain_end", 0.20}}},
                          {"mu_ss", {{"value", mu}, {"standard_error", 0.01}}},
                          {"band", {{"t_b", 1.0e-3}, {"se_t_b", 1e-4}}},
                          {"dissipation_fractions",
                           {{"sliding", 0.7}, {"rolling_plastic", 0.2}, {"rolling_viscous", 0.1}, {"normal_viscous", 0.0},
                            {"tangential_viscous", 0.0}, {"chi_r", 0.3}, {"chi_v", 0.1}}}};
  std::ofstream(dir / "homogenize_checks.json") << nlohmann::json{{"stages", {stage}}}.dump();
  std::ofstream(dir / "params_stage_1.json")
      << nlohmann::json{{"parameters", {{"d50", {{"value", 2.5e-4}}}}}}.dump();
}

}  // namespace

TEST(StudyAggregate, RunRecordsAndEnsemblesByHand) {
  const fs::path d = TempDir("aggregate");
  // a study over two seeds, one point: its plan gives the two run folders
  std::ofstream(d / "s.toml") << "[study]\nbase = \"" << kTiny << "\"\nseeds = [1, 2]\n[[axes]]\nlabel = \"mu_r\"\n"
                              << "key = \"material.rolling_friction\"\nvalues = [0.5]\n";
  const st::Study study = st::ParseStudyFile((d / "s.toml").string());
  const st::StudyPlan plan = st::MakePlan(study, d.string());
  ASSERT_EQ(plan.jobs.size(), 2u);
  const std::string scene = gouge::dem::ResolvedSceneToml(gouge::dem::ParseSceneText(plan.jobs[0].scene_text, "x"));
  FakeRun(plan.jobs[0].dir, scene, 0.60, 0.0);
  FakeRun(plan.jobs[1].dir, scene, 0.64, 1.0);

  const auto r0 = st::ReadRunRecords(plan.jobs[0].dir, 0);
  ASSERT_EQ(r0.size(), 1u);
  EXPECT_EQ(r0[0].stage, 1);
  EXPECT_TRUE(r0[0].steady);
  // the steady window 0.10..0.20 holds the rows at 0.10, 0.15, 0.20
  EXPECT_DOUBLE_EQ(r0[0].q.at("omega_z_mean"), (2 + 3 + 4) / 3.0);
  EXPECT_DOUBLE_EQ(r0[0].q.at("omega_abs_mean"), (4 + 6 + 8) / 3.0);
  EXPECT_DOUBLE_EQ(r0[0].q.at("omega_z_abs_mean"), (2.5 + 3.5 + 4.5) / 3.0);
  EXPECT_DOUBLE_EQ(r0[0].q.at("omega_rms"), (6 + 9 + 12) / 3.0);
  EXPECT_NEAR(r0[0].q.at("height"), 2.7e-3, 1e-15);
  EXPECT_DOUBLE_EQ(r0[0].q.at("mu_ss"), 0.60);
  EXPECT_DOUBLE_EQ(r0[0].mu_ss_se, 0.01);
  EXPECT_DOUBLE_EQ(r0[0].q.at("t_b_over_d50"), 4.0);
  EXPECT_DOUBLE_EQ(r0[0].q.at("f_rolling_plastic"), 0.2);

  std::vector<st::StageRecord> all = r0;
  for (const auto& r : st::ReadRunRecords(plan.jobs[1].dir, 1)) all.push_back(r);
  const auto ens = st::MakeEnsembles(plan, all);
  ASSERT_EQ(ens.size(), 1u);
  // mu: 0.60 and 0.64 -> mean 0.62, s = 0.02 sqrt(2), SE = s / sqrt(2) = 0.02
  EXPECT_NEAR(ens[0].q.at("mu_ss").mean, 0.62, 1e-14);
  EXPECT_NEAR(ens[0].q.at("mu_ss").se, 0.02, 1e-14);
  // <|w|>: 6 and 7 -> mean 6.5, SE 0.5
  EXPECT_NEAR(ens[0].q.at("omega_abs_mean").mean, 6.5, 1e-14);
  EXPECT_NEAR(ens[0].q.at("omega_abs_mean").se, 0.5, 1e-14);

  st::WriteResults(study, plan, all, ens, d.string());
  const std::string csv = ReadText((d / "results.csv").string());
  EXPECT_NE(csv.find("kind,set,run,dir,mu_r,mu_r_value,seed,stage"), std::string::npos) << csv.substr(0, 200);
  EXPECT_NE(csv.find("\nensemble,"), std::string::npos);
  EXPECT_NE(csv.find(",0.62,0.02,"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(d / "results.h5"));

  // a run without homogenize outputs is an error naming the file
  fs::remove(fs::path(plan.jobs[1].dir) / "homogenize_checks.json");
  std::string source;
  ErrorKey([&] { st::ReadRunRecords(plan.jobs[1].dir, 1); }, &source);
  EXPECT_NE(source.find("homogenize_checks.json"), std::string::npos);
  fs::remove_all(d);
}
