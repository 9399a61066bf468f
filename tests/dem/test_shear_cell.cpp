// A short sheared layer end to end (data/scenes/tiny.toml): the servo reaches and holds the target
// stress, the time series has every column with finite values, mu is positive, the run folder is whole.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dem/run.h"
#include "dem/scene.h"
#include "dem/timeseries.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<double> Column(const std::string& name) const {
    std::vector<double> out;
    for (std::size_t k = 0; k < header.size(); ++k) {
      if (header[k] != name) continue;
      for (const auto& r : rows) out.push_back(r[k]);
    }
    return out;
  }
};

Table ReadCsv(const fs::path& path) {
  Table t;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::stringstream h(line);
  for (std::string c; std::getline(h, c, ',');) t.header.push_back(c);
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::vector<double> row;
    for (std::string c; std::getline(r, c, ',');) row.push_back(std::stod(c));
    t.rows.push_back(row);
  }
  return t;
}

class ShearCell : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml"));
    // ctest runs each test in its own process, in parallel: one folder per process
    dir_ = fs::temp_directory_path() / ("gouge_test_shear_cell_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    RunOptions o;
    o.out_dir = dir_.string();
    o.progress = false;
    summary_ = new RunSummary(RunScene(*scene_, o));
    table_ = new Table(ReadCsv(dir_ / "timeseries.csv"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_);
    delete scene_;
    delete summary_;
    delete table_;
  }
  static Scene* scene_;
  static RunSummary* summary_;
  static Table* table_;
  static fs::path dir_;
};
Scene* ShearCell::scene_ = nullptr;
RunSummary* ShearCell::summary_ = nullptr;
Table* ShearCell::table_ = nullptr;
fs::path ShearCell::dir_;

TEST_F(ShearCell, RunFolderIsWhole) {
  for (const char* f : {"scene.toml", "timeseries.csv", "summary.txt", "restart/stage_0.restart", "restart/stage_1.restart"}) {
    EXPECT_TRUE(fs::exists(dir_ / f)) << f;
  }
  // the resolved scene written there parses to the same scene
  const Scene again = ParseSceneFile((dir_ / "scene.toml").string());
  EXPECT_EQ(ResolvedSceneToml(again).substr(ResolvedSceneToml(again).find("[scene]")),
            ResolvedSceneToml(*scene_).substr(ResolvedSceneToml(*scene_).find("[scene]")));
}

TEST_F(ShearCell, TimeseriesHasEveryColumnAndFiniteValues) {
  for (const char* c : kTimeseriesColumns) {
    EXPECT_NE(std::find(table_->header.begin(), table_->header.end(), c), table_->header.end()) << c;
  }
  ASSERT_GT(table_->rows.size(), 50u);
  for (const auto& r : table_->rows) {
    ASSERT_EQ(r.size(), table_->header.size());
    for (double v : r) ASSERT_TRUE(std::isfinite(v));
  }
}

TEST_F(ShearCell, ServoReachesTheTargetAndHoldsItWhileShearing) {
  ASSERT_EQ(summary_->stages.size(), 2u);
  EXPECT_TRUE(summary_->stages[0].completed) << "compaction did not settle";
  EXPECT_TRUE(summary_->stages[1].completed);
  const double target = scene_->stages[1].normal_stress;
  // mean normal stress over the second half of the shear stage within 3 % of the target (400 grains:
  // the mean of a noisy signal over 0.15 strain; the quick scene asks for 1 %)
  EXPECT_NEAR(summary_->stages[1].normal_stress_mean, target, 0.03 * target);
  EXPECT_LT(summary_->stages[1].normal_stress_std, 0.2 * target);
}

TEST_F(ShearCell, FrictionIsFinitePositiveAndGranular) {
  const auto stage = table_->Column("stage");
  const auto mu = table_->Column("mu");
  const auto strain = table_->Column("stage_strain");
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < mu.size(); ++k) {
    if (stage[k] == 1 && strain[k] > 0.1) {
      EXPECT_GT(mu[k], 0.0);
      sum += mu[k];
      ++n;
    }
  }
  ASSERT_GT(n, 10);
  // frictional spheres with rolling resistance: macroscopic friction between 0.2 and 1
  EXPECT_GT(sum / n, 0.2);
  EXPECT_LT(sum / n, 1.0);
  // the stage stops on the first step at or past its strain: at most one step's strain increment over
  const double step_strain = scene_->stages[1].velocity * scene_->dt / summary_->stages[1].height_mean;
  EXPECT_GE(summary_->stages[1].strain_reached, 0.3 - 1e-12);
  EXPECT_LE(summary_->stages[1].strain_reached, 0.3 + 1.1 * step_strain);
}

TEST_F(ShearCell, EnergyLedgerIsClosedToAFewPercent) {
  // plate work = kinetic + elastic + dissipated, up to the explicit scheme's drift
  const auto rel = table_->Column("energy_residual_rel");
  const auto work = table_->Column("plate_work");
  ASSERT_FALSE(rel.empty());
  EXPECT_GT(work.back(), 0.0);
  EXPECT_LT(std::abs(rel.back()), 0.05);
}

TEST_F(ShearCell, SameSeedSamePacking) {
  // insertion and the whole run are deterministic: a second run reproduces the first row for row
  const fs::path dir2 = fs::temp_directory_path() / ("gouge_test_shear_cell_b_" + std::to_string(::getpid()));
  fs::remove_all(dir2);
  Scene short_scene = *scene_;
  RunOptions o;
  o.out_dir = dir2.string();
  o.progress = false;
  o.max_steps = 20000;
  RunScene(short_scene, o);
  const Table again = ReadCsv(dir2 / "timeseries.csv");
  ASSERT_GT(again.rows.size(), 10u);
  for (std::size_t k = 0; k < again.rows.size(); ++k) EXPECT_EQ(again.rows[k], table_->rows[k]) << "row " << k;
  fs::remove_all(dir2);
}

}  // namespace
}  // namespace gouge::dem
