// Restart files and the pieces of resume: the run progress round-trips with the state, a truncated or
// foreign restart is a InputError, the newest restart is chosen, timeseries.csv is cut back to a step
// (dropping a row cut by a kill), and the resolved scene reads back to the same numbers, bit for bit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/restart.h"
#include "dem/resume.h"
#include "common/input_error.h"
#include "scene_fixture.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "restart");
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

EngineState SomeState(std::int64_t step) {
  const Scene scene = ParseSceneText(testing::BaseSceneText(), "fixture");
  Engine engine = testing::MakeEngine(scene, {{0.004, 0.005, 0.005}, {0.006, 0.005, 0.005}},
                                      {{1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}}, 0.001, 0.0, 0.01);
  EngineState s = engine.state();
  s.step = step;
  s.time = 1e-8 * static_cast<double>(step);
  s.servo_integral = -1.25e-4;
  return s;
}

TEST(Restart, ProgressAndStateRoundTrip) {
  const fs::path dir = TempDir("gouge_restart_rt");
  const EngineState a = SomeState(777);
  RunProgress p;
  p.stage = 2;
  p.stage_started = true;
  p.stage_start_step = 500;
  p.strain = 0.375;
  p.stage_strain = 0.125;
  p.next_output = 0.13;
  p.next_snapshot = 0.15;
  p.next_vtk = 0.2;
  p.top_sum[1] = 12.5;
  p.bottom_sum[0] = -3.0;
  p.sum_steps = 42;
  p.settle_count = 7;
  p.settle_errors[4] = 0.01;
  p.settle_heights[0] = 2e-3;
  p.scene_hash = 99;
  p.finished = {{20000, 0.0, 3.5, 1e-4, 1}, {30000, 0.3, 4.5, 0.0, 0}};
  WriteRestart((dir / "restart" / "latest.restart").string(), a, p);
  EXPECT_FALSE(fs::exists(dir / "restart" / "latest.restart.tmp"));
  EngineState b;
  RunProgress q;
  ReadRestart((dir / "restart" / "latest.restart").string(), 99, b, q);
  EXPECT_EQ(b.step, 777);
  EXPECT_EQ(b.particles.x, a.particles.x);
  EXPECT_EQ(b.particles.v, a.particles.v);
  EXPECT_EQ(b.servo_integral, a.servo_integral);
  EXPECT_EQ(q.stage, 2);
  EXPECT_TRUE(q.stage_started);
  EXPECT_EQ(q.next_vtk, 0.2);
  EXPECT_EQ(q.top_sum[1], 12.5);
  EXPECT_EQ(q.sum_steps, 42);
  EXPECT_EQ(q.settle_errors[4], 0.01);
  ASSERT_EQ(q.finished.size(), 2u);
  EXPECT_EQ(q.finished[1].steps, 30000);
  EXPECT_EQ(q.finished[1].strain_reached, 0.3);
  EXPECT_EQ(q.finished[0].completed, 1);
  // another scene, or a cut file, is refused with the file named
  EXPECT_THROW(ReadRestart((dir / "restart" / "latest.restart").string(), 98, b, q), InputError);
  const std::string bytes = Slurp(dir / "restart" / "latest.restart");
  std::ofstream(dir / "restart" / "cut.restart", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    ReadRestart((dir / "restart" / "cut.restart").string(), 99, b, q);
    ADD_FAILURE() << "a truncated restart was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.restart"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Restart files of the older layout store the plate slots for every grain; they are read
// into the slots of the near grains (PlateContactSlots), and slots fitting neither layout are refused.
TEST(Restart, PlateSlotsStoredPerGrainAreReadAsTheNearGrainsSlots) {
  const fs::path dir = TempDir("gouge_restart_slots");
  EngineState a = SomeState(5);
  constexpr int h = 6;
  const int n = a.particles.size();
  ASSERT_EQ(n, 2);
  a.near_plates = {1};
  a.plate_slots.Resize(1, h);
  a.plate_slots.key = {7, -1, 65536 + 3, -1};
  for (std::size_t c = 0; c < a.plate_slots.history.size(); ++c) a.plate_slots.history[c] = 0.5 + static_cast<double>(c);
  EngineState per_grain = a;
  per_grain.plate_slots.Resize(n, h);
  per_grain.plate_slots.Take(a.plate_slots, 0, 1, h);  // grain 1's slots at grain 1, grain 0's empty
  per_grain.plate_slots.history[3] = -2.0;             // a stale number in an empty slot of grain 0
  const std::string path = (dir / "restart" / "old.restart").string();
  RunProgress p, q;
  p.scene_hash = 1;
  WriteRestart(path, per_grain, p);
  EngineState b;
  ReadRestart(path, 1, b, q);
  EXPECT_EQ(b.near_plates, a.near_plates);
  EXPECT_EQ(b.plate_slots.key, a.plate_slots.key);
  EXPECT_EQ(b.plate_slots.history, a.plate_slots.history);
  // the near grains' layout reads as written
  WriteRestart(path, a, p);
  ReadRestart(path, 1, b, q);
  EXPECT_EQ(b.plate_slots.key, a.plate_slots.key);
  EXPECT_EQ(b.plate_slots.history, a.plate_slots.history);
  // slots for three grains of two: refused, the file named
  EngineState bad = a;
  bad.plate_slots.Resize(3, h);
  WriteRestart(path, bad, p);
  try {
    ReadRestart(path, 1, b, q);
    ADD_FAILURE() << "plate slots for 3 of 2 grains were read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("old.restart"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("plate contact slots"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Restart, TheNewestRestartIsChosenAndAStageEndWinsATie) {
  const fs::path dir = TempDir("gouge_restart_choose");
  EXPECT_THROW(ChooseRestart(dir.string()), InputError);
  RunProgress p;
  p.stage = 1;
  WriteRestart((dir / "restart" / "stage_0.restart").string(), SomeState(1000), p);
  p.stage = 1;
  p.stage_started = true;
  WriteRestart((dir / "restart" / "latest.restart").string(), SomeState(3000), p);
  EXPECT_EQ(fs::path(ChooseRestart(dir.string())).filename(), "latest.restart");
  p.stage = 2;
  p.stage_started = false;
  WriteRestart((dir / "restart" / "stage_1.restart").string(), SomeState(3000), p);
  std::ofstream(dir / "restart" / "failed.restart") << "never resumed";
  EXPECT_EQ(fs::path(ChooseRestart(dir.string())).filename(), "stage_1.restart");
  fs::remove_all(dir);
}

TEST(Resume, TimeseriesIsCutBackToTheRestartStep) {
  const fs::path dir = TempDir("gouge_resume_csv");
  std::string header;
  for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) header += std::string(k ? "," : "") + kTimeseriesColumns[k];
  auto row = [](int step) {
    std::string r = std::to_string(step);
    for (std::size_t k = 1; k < kTimeseriesColumnCount; ++k) r += ",0.5";
    return r + "\n";
  };
  const fs::path csv = dir / "timeseries.csv";
  std::ofstream(csv) << header << "\n" << row(100) << row(200) << row(300) << row(400).substr(0, 20);
  auto rows = TruncateTimeseriesCsv(csv.string(), 250);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1][0], 200.0);
  EXPECT_EQ(Slurp(csv), header + "\n" + row(100) + row(200));
  // a kill in the middle of the last row: the cut row goes, the complete ones stay
  std::ofstream(csv) << header << "\n" << row(100) << row(200).substr(0, 30);
  EXPECT_EQ(TruncateTimeseriesCsv(csv.string(), 1000).size(), 1u);
  std::ofstream(csv) << "not,a,gouge,file\n";
  EXPECT_THROW(TruncateTimeseriesCsv(csv.string(), 1000), InputError);
  // another version's columns (one fewer): refused with the count and what to do
  std::ofstream(csv) << header.substr(0, header.rfind(',')) << "\n" << row(100);
  try {
    TruncateTimeseriesCsv(csv.string(), 1000);
    ADD_FAILURE() << "a time series of other columns was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), std::to_string(kTimeseriesColumnCount - 1) + " columns");
    EXPECT_NE(std::string(e.what()).find("another version"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Resume, ResolvedSceneReadsBackToTheSameBits) {
  const Scene a = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/quick.toml");
  const Scene b = ParseSceneText(ResolvedSceneToml(a), "resolved");
  EXPECT_EQ(a.dt, b.dt);  // dt = 0.2 Rayleigh steps: not a short decimal
  EXPECT_EQ(a.radii, b.radii);
  EXPECT_EQ(a.servo_gain, b.servo_gain);
  EXPECT_EQ(a.servo_integral_time, b.servo_integral_time);
  EXPECT_EQ(a.skin, b.skin);
  EXPECT_EQ(a.tooth_width, b.tooth_width);
  EXPECT_EQ(a.stages[0].settle_velocity, b.stages[0].settle_velocity);
  EXPECT_TRUE(b.output_vtk);
  EXPECT_EQ(b.vtk_strain, a.vtk_strain);
  EXPECT_EQ(ResolvedSceneToml(b).substr(ResolvedSceneToml(b).find("[scene]")),
            ResolvedSceneToml(a).substr(ResolvedSceneToml(a).find("[scene]")));
}

TEST(OutputKeys, VtkSpacingWithoutVtkIsAnError) {
  const std::string base = testing::BaseSceneText();
  EXPECT_FALSE(ParseSceneText(base, "x").output_vtk);
  const Scene on = ParseSceneText(base + "\n[output]\nvtk = true\nvtk_strain = 0.02\n", "x");
  EXPECT_TRUE(on.output_vtk);
  EXPECT_EQ(on.vtk_strain, 0.02);
  try {
    ParseSceneText(base + "\n[output]\nvtk_strain = 0.02\n", "x.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.vtk_strain"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("output.vtk = true"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseSceneText(base + "\n[output]\nvtk = true\nvtk_strain = 0.0\n", "x"), InputError);
}

TEST(OutputKeys, VtkDataModeDefaultsToInlineBinaryAndNeedsVtk) {
  const std::string base = testing::BaseSceneText();
  EXPECT_EQ(ParseSceneText(base + "\n[output]\nvtk = true\n", "x").vtk_data_mode, VtkDataMode::kBinary);
  const Scene appended = ParseSceneText(base + "\n[output]\nvtk = true\nvtk_data_mode = \"appended\"\n", "x");
  EXPECT_EQ(appended.vtk_data_mode, VtkDataMode::kAppended);
  EXPECT_EQ(ParseSceneText(ResolvedSceneToml(appended), "resolved").vtk_data_mode, VtkDataMode::kAppended);
  EXPECT_THROW(ParseSceneText(base + "\n[output]\nvtk = true\nvtk_data_mode = \"raw\"\n", "x"), InputError);
  try {
    ParseSceneText(base + "\n[output]\nvtk_data_mode = \"binary\"\n", "x.toml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.vtk_data_mode"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("output.vtk = true"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gouge::dem
