// The run folder's outputs end to end, through the `gouge` binary (GOUGE_BINARY): VTK collections and
// files as ParaView and `gouge render` read them, run.h5 read back from Python, and restart: a run
// stopped and resumed, killed with SIGKILL or interrupted with SIGINT, then resumed, gives the same
// run folder as a run that was never stopped, bit for bit.
#include <gtest/gtest.h>

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <vtkCellData.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "dem/restart.h"
#include "dem/timeseries.h"
#include "dem/writers/run_h5.h"
#include "dem/writers/vtk_writer.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path Temp(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("gouge_out_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

// exit code of `gouge ARGS` (stdout and stderr to files next to `log`)
int Gouge(const std::string& args, const fs::path& log, const std::string& prefix = "") {
  const std::string cmd = prefix + std::string(GOUGE_BINARY) + " " + args + " > " + log.string() + ".out 2> " +
                          log.string() + ".err";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// `gouge run` as a child process that the test can signal
pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen((log.string() + ".out").c_str(), "w", stdout);
    std::freopen((log.string() + ".err").c_str(), "w", stderr);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(GOUGE_BINARY));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(GOUGE_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

// step of the last complete row of timeseries.csv (0 if none yet)
long long LastCsvStep(const fs::path& csv) {
  const std::string text = Slurp(csv);
  const auto end = text.rfind('\n');
  if (end == std::string::npos || end == 0) return 0;
  const auto start = text.rfind('\n', end - 1);
  if (start == std::string::npos) return 0;
  return std::atoll(text.c_str() + start + 1);
}

void WaitForStep(pid_t pid, const fs::path& dir, long long step) {
  const auto t0 = std::chrono::steady_clock::now();
  while (LastCsvStep(dir / "timeseries.csv") < step) {
    ASSERT_EQ(waitpid(pid, nullptr, WNOHANG), 0) << "the child run ended before step " << step;
    ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::minutes(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

EngineState ReadState(const fs::path& path) {
  std::int64_t step = 0;
  RunProgress progress;
  ReadRestartHeader(path.string(), step, progress);
  EngineState s;
  ReadRestart(path.string(), progress.scene_hash, s, progress);
  return s;
}

void ExpectSameState(const EngineState& a, const EngineState& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.particles.x, b.particles.x);
  EXPECT_EQ(a.particles.v, b.particles.v);
  EXPECT_EQ(a.particles.w, b.particles.w);
  EXPECT_EQ(a.particles.theta, b.particles.theta);
  EXPECT_EQ(a.particles.f, b.particles.f);
  EXPECT_EQ(a.particles.t, b.particles.t);
  EXPECT_EQ(a.particles.image_x, b.particles.image_x);
  EXPECT_EQ(a.list.partners(), b.list.partners());
  EXPECT_EQ(a.list.history(), b.list.history());
  EXPECT_EQ(a.plate_slots.history, b.plate_slots.history);
  EXPECT_EQ(a.top.base_y, b.top.base_y);
  EXPECT_EQ(a.bottom.x_offset, b.bottom.x_offset);
  EXPECT_EQ(a.servo_integral, b.servo_integral);
  EXPECT_EQ(a.plate_work, b.plate_work);
}

std::vector<std::vector<double>> H5Timeseries(const fs::path& run) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen((run / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << run;
  std::vector<std::vector<double>> columns;
  if (f < 0) return columns;
  for (const char* name : kTimeseriesColumns) {
    const hid_t ds = H5Dopen2(f, (std::string("/timeseries/") + name).c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space, &n, nullptr);
    std::vector<double> v(n);
    if (n > 0) H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    columns.push_back(v);
    H5Sclose(space);
    H5Dclose(ds);
  }
  H5Fclose(f);
  return columns;
}

// The outputs of a resumed run folder equal those of the uninterrupted reference.
void ExpectSameRunFolder(const fs::path& run, const fs::path& ref) {
  EXPECT_EQ(Slurp(run / "timeseries.csv"), Slurp(ref / "timeseries.csv")) << run;
  EXPECT_EQ(H5Timeseries(run), H5Timeseries(ref));
  EXPECT_EQ(ListSnapshots(run.string()), ListSnapshots(ref.string()));
  for (const char* kind : VtkRunWriter::kKinds) {
    const std::string pvd = std::string("vtk/") + kind + ".pvd";
    EXPECT_EQ(Slurp(run / pvd), Slurp(ref / pvd)) << pvd;
  }
  const auto snaps = ListSnapshots(ref.string());
  ASSERT_FALSE(snaps.empty());
  EXPECT_EQ(ReadSnapshot(run.string(), snaps.back()).particles.x, ReadSnapshot(ref.string(), snaps.back()).particles.x);
  const std::string last_vtu = ReadPvd((ref / "vtk" / "particles.pvd").string()).back().file;
  EXPECT_EQ(Slurp(run / "vtk" / last_vtu), Slurp(ref / "vtk" / last_vtu)) << last_vtu;
  ExpectSameState(ReadState(run / "restart" / "stage_1.restart"), ReadState(ref / "restart" / "stage_1.restart"));
}

class OutputRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // the tiny scene with every output on: VTK and HDF5 every 5 % strain, restarts every 1000 steps
    std::string text = Slurp(fs::path(GOUGE_SOURCE_DIR) / "data/scenes/tiny.toml");
    const std::string own_period = "snapshot_strain = 0.01";  // tiny's own snapshot period, replaced below
    if (text.find(own_period) != std::string::npos) text.replace(text.find(own_period), own_period.size(), "");
    const std::string from = "compress_every_steps = 500";
    text.replace(text.find(from), from.size(),
                 from + "\nhdf5 = true\nsnapshot_strain = 0.05\nvtk = true\nvtk_strain = 0.05\nrestart_every_steps = 1000");
    scene_ = new fs::path(Temp("scene.toml"));
    std::ofstream(*scene_) << text;
    ref_ = new fs::path(Temp("ref"));
    ASSERT_EQ(Gouge("run " + scene_->string() + " --out " + ref_->string() + " --quiet", *ref_), 0)
        << Slurp(ref_->string() + ".err");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*ref_);
    fs::remove(*scene_);
    delete ref_;
    delete scene_;
  }
  static fs::path* scene_;
  static fs::path* ref_;
};
fs::path* OutputRun::scene_ = nullptr;
fs::path* OutputRun::ref_ = nullptr;

TEST_F(OutputRun, PvdListsEveryFileWithIncreasingTimes) {
  const fs::path vtk = *ref_ / "vtk";
  std::vector<double> particle_times;
  for (const char* kind : VtkRunWriter::kKinds) {
    const auto entries = ReadPvd((vtk / (std::string(kind) + ".pvd")).string());
    ASSERT_GE(entries.size(), 7u) << kind;  // 1 after compaction + 6 in 0.3 strain at 0.05
    std::set<std::string> listed;
    for (std::size_t k = 0; k < entries.size(); ++k) {
      listed.insert(entries[k].file);
      EXPECT_TRUE(fs::exists(vtk / entries[k].file)) << entries[k].file;
      if (k > 0) {
        EXPECT_GT(entries[k].time, entries[k - 1].time) << kind << " " << k;
      }
    }
    std::set<std::string> on_disk;
    for (const auto& e : fs::directory_iterator(vtk)) {
      const std::string name = e.path().filename().string();
      if (name.rfind(std::string(kind) + "_", 0) == 0) on_disk.insert(name);
    }
    EXPECT_EQ(listed, on_disk) << kind;
    std::vector<double> times;
    for (const auto& e : entries) times.push_back(e.time);
    if (particle_times.empty()) particle_times = times;
    EXPECT_EQ(times, particle_times) << kind;
  }
  // the VTK snapshots are the HDF5 snapshots (same steps, same grains)
  const auto snaps = ListSnapshots(ref_->string());
  ASSERT_EQ(snaps.size(), particle_times.size());
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    const Snapshot s = ReadSnapshot(ref_->string(), snaps[k]);
    EXPECT_EQ(s.time, particle_times[k]);
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    reader->SetFileName((vtk / ReadPvd((vtk / "particles.pvd").string())[k].file).c_str());
    reader->Update();
    ASSERT_EQ(reader->GetOutput()->GetNumberOfPoints(), static_cast<vtkIdType>(s.particles.size()));
    for (vtkIdType i = 0; i < reader->GetOutput()->GetNumberOfPoints(); ++i) {
      double x[3];
      reader->GetOutput()->GetPoint(i, x);
      for (int d = 0; d < 3; ++d) ASSERT_EQ(x[d], s.particles.x(d, i));
    }
  }
}

TEST_F(OutputRun, ContactLinesNeverExceedTheLargestContactLength) {
  const double r_max = 0.2e-3;  // tiny.toml's largest radius
  const fs::path vtk = *ref_ / "vtk";
  std::size_t lines = 0;
  for (const auto& e : ReadPvd((vtk / "contacts.pvd").string())) {
    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    reader->SetFileName((vtk / e.file).c_str());
    reader->Update();
    vtkPolyData* poly = reader->GetOutput();
    vtkDataArray* partner = poly->GetCellData()->GetArray(vtk_fields::kPartner);
    ASSERT_NE(partner, nullptr);
    for (vtkIdType c = 0; c < poly->GetNumberOfCells(); ++c) {
      double a[3], b[3];
      poly->GetPoint(poly->GetCell(c)->GetPointId(0), a);
      poly->GetPoint(poly->GetCell(c)->GetPointId(1), b);
      const double len = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
      // a pair touches within r_p + r_q <= 2 r_max, a plate within the grain's radius
      const double longest = partner->GetComponent(c, 0) == 0 ? 2.0 * r_max : r_max;
      ASSERT_LE(len, longest) << e.file << " line " << c;
      ASSERT_GT(len, 0.0);
      ++lines;
    }
  }
  EXPECT_GT(lines, 1000u);
}

TEST_F(OutputRun, RunH5ReadBackFromPythonMatchesTheCsvAndTheGrainCount) {
  const std::string cmd = std::string(GOUGE_PYTHON) + " " + GOUGE_SOURCE_DIR + "/tests/dem/check_run_h5.py " +
                          ref_->string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // and it can fail: a run.h5 whose time series lost its last row no longer matches the CSV
  const fs::path cut = Temp("cut_h5");
  fs::copy(*ref_, cut, fs::copy_options::recursive);
  {
    RunH5Writer w(cut.string(), "", "", true);
    w.TruncateAfterStep(static_cast<std::int64_t>(LastCsvStep(cut / "timeseries.csv")) - 1);
  }
  const std::string bad = std::string(GOUGE_PYTHON) + " " + GOUGE_SOURCE_DIR + "/tests/dem/check_run_h5.py " +
                          cut.string() + " 2> /dev/null";
  EXPECT_NE(std::system(bad.c_str()), 0);
  fs::remove_all(cut);
}

TEST_F(OutputRun, ParaViewScriptFindsEveryFileAndArrayThroughVtkReaders) {
  const std::string script = std::string(GOUGE_SOURCE_DIR) + "/scripts/paraview/gouge_open.py";
  EXPECT_EQ(std::system((std::string(GOUGE_PYTHON) + " " + script + " --check " + ref_->string()).c_str()), 0);
  const fs::path broken = Temp("broken_vtk");
  fs::copy(*ref_, broken, fs::copy_options::recursive);
  fs::remove(broken / "vtk" / "contacts_000003.vtp");
  EXPECT_NE(std::system((std::string(GOUGE_PYTHON) + " " + script + " --check " + broken.string() + " 2> /dev/null").c_str()), 0);
  fs::remove_all(broken);
}

TEST_F(OutputRun, RenderWritesARealImageOfTheRequestedSize) {
  for (const char* color : {"rotation_rate", "rolling", "velocity"}) {
    const fs::path png = Temp(std::string("render_") + color + ".png");
    ASSERT_EQ(Gouge("render " + ref_->string() + " --color " + color + " --snapshot 3 --width 320 --height 240 --out " +
                        png.string(), png, "xvfb-run -a "),
              0)
        << Slurp(png.string() + ".err");
    auto reader = vtkSmartPointer<vtkPNGReader>::New();
    ASSERT_TRUE(reader->CanReadFile(png.c_str())) << png;
    reader->SetFileName(png.c_str());
    reader->Update();
    vtkImageData* image = reader->GetOutput();
    int dims[3];
    image->GetDimensions(dims);
    EXPECT_EQ(dims[0], 320);
    EXPECT_EQ(dims[1], 240);
    vtkDataArray* pixels = image->GetPointData()->GetScalars();
    ASSERT_GE(pixels->GetNumberOfComponents(), 3);
    std::set<long> colours;
    for (vtkIdType i = 0; i < pixels->GetNumberOfTuples(); ++i) {
      colours.insert(static_cast<long>(pixels->GetComponent(i, 0)) * 65536 +
                     static_cast<long>(pixels->GetComponent(i, 1)) * 256 + static_cast<long>(pixels->GetComponent(i, 2)));
    }
    EXPECT_GT(colours.size(), 50u) << color;  // shaded, coloured spheres, not a blank or flat image
    fs::remove(png);
  }
}

TEST_F(OutputRun, RenderOfARunWithoutVtkIsAOneLineErrorWithCodeTwo) {
  const fs::path dir = Temp("no_vtk");
  fs::create_directories(dir);
  const fs::path log = Temp("no_vtk_log");
  EXPECT_EQ(Gouge("render " + dir.string() + " --out " + (dir / "a.png").string(), log, "xvfb-run -a "), 2);
  const std::string err = Slurp(log.string() + ".err");
  EXPECT_NE(err.find((dir / "vtk" / "particles.pvd").string()), std::string::npos) << err;
  EXPECT_NE(err.find("output.vtk = true"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(Gouge("render " + ref_->string() + " --snapshot 99 --out " + (dir / "a.png").string(), log, "xvfb-run -a "), 2);
  EXPECT_NE(Slurp(log.string() + ".err").find("--snapshot"), std::string::npos);
  fs::remove_all(dir);
}

TEST_F(OutputRun, StopAndResumeGivesTheSameStateBitForBit) {
  // 2N steps in one go against N steps, stop, resume, N steps; N inside compaction, 2N in shear
  const long long n = 15000;
  const fs::path a = Temp("a"), b = Temp("b");
  ASSERT_EQ(Gouge("run " + scene_->string() + " --out " + a.string() + " --quiet --max-steps " + std::to_string(2 * n), a), 0);
  ASSERT_EQ(Gouge("run " + scene_->string() + " --out " + b.string() + " --quiet --max-steps " + std::to_string(n), b), 0);
  EXPECT_NE(Slurp(b.string() + ".err").find("gouge run --resume"), std::string::npos);
  ASSERT_EQ(ReadState(b / "restart" / "latest.restart").step, n);
  ASSERT_EQ(Gouge("run --resume " + b.string() + " --quiet --max-steps " + std::to_string(2 * n), b), 0)
      << Slurp(b.string() + ".err");
  const EngineState sa = ReadState(a / "restart" / "latest.restart"), sb = ReadState(b / "restart" / "latest.restart");
  EXPECT_EQ(sa.step, 2 * n);
  ExpectSameState(sa, sb);
  EXPECT_EQ(Slurp(a / "timeseries.csv"), Slurp(b / "timeseries.csv"));
  // and on to the end: the same run folder as the run that never stopped
  ASSERT_EQ(Gouge("run --resume " + b.string() + " --quiet", b), 0) << Slurp(b.string() + ".err");
  ExpectSameRunFolder(b, *ref_);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_F(OutputRun, KilledRunResumesWithoutGapOrDuplicate) {
  const fs::path k = Temp("killed");
  const pid_t pid = Spawn({"run", scene_->string(), "--out", k.string(), "--quiet"}, k);
  WaitForStep(pid, k, 40000);  // in the shear stage, where snapshots and rows are written
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_GT(LastCsvStep(k / "timeseries.csv"), ReadState(k / "restart" / "latest.restart").step - 1);
  ASSERT_EQ(Gouge("run --resume " + k.string() + " --quiet", k), 0) << Slurp(k.string() + ".err");
  ExpectSameRunFolder(k, *ref_);
  fs::remove_all(k);
}

TEST_F(OutputRun, SigintFlushesWritesARestartAndExitsCleanly) {
  const fs::path k = Temp("sigint");
  const pid_t pid = Spawn({"run", scene_->string(), "--out", k.string(), "--quiet"}, k);
  WaitForStep(pid, k, 30000);
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT);
  const std::string err = Slurp(k.string() + ".err");
  EXPECT_NE(err.find("interrupted by SIGINT"), std::string::npos) << err;
  EXPECT_NE(err.find("gouge run --resume " + k.string()), std::string::npos) << err;
  // the restart is at the last step run, and the time series is on disk up to it
  const EngineState s = ReadState(k / "restart" / "latest.restart");
  EXPECT_GE(s.step, LastCsvStep(k / "timeseries.csv"));
  ASSERT_EQ(Gouge("run --resume " + k.string() + " --quiet", k), 0) << Slurp(k.string() + ".err");
  ExpectSameRunFolder(k, *ref_);
  fs::remove_all(k);
}

TEST_F(OutputRun, ResumeErrorsAreOneLineWithCodeTwo) {
  const fs::path dir = Temp("no_restart");
  fs::create_directories(dir);
  fs::copy_file(*ref_ / "scene.toml", dir / "scene.toml");
  const fs::path log = Temp("resume_log");
  EXPECT_EQ(Gouge("run --resume " + dir.string(), log), 2);
  std::string err = Slurp(log.string() + ".err");
  EXPECT_NE(err.find((dir / "restart").string()), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(Gouge("run --resume " + (dir / "nothing").string(), log), 2);
  EXPECT_NE(Slurp(log.string() + ".err").find("--resume"), std::string::npos);
  // a finished run is left alone
  const std::string csv = Slurp(*ref_ / "timeseries.csv");
  EXPECT_EQ(Gouge("run --resume " + ref_->string(), log), 2);
  EXPECT_NE(Slurp(log.string() + ".err").find("complete"), std::string::npos);
  EXPECT_EQ(Slurp(*ref_ / "timeseries.csv"), csv);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gouge::dem
