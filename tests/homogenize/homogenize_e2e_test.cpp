// `gouge homogenize` on a real run (the tiny scene, about 10 s): the plate-force check C1 (layer-mean
// sigma_xy and sigma_yy against the top-plate force over its area, within 2 %), the energy balance C5
// (plate work = dissipated + change of stored elastic + kinetic, within 1 %), the mass check C4 redone
// here from the written density profile, params.json read back by ReadParams, the /profiles group of
// run.h5, and the one-line errors with exit code 2 for bad input.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "dem/run_identity.h"
#include "dem/writers/run_h5.h"
#include "homogenize/parameter_export.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out, err;
};

fs::path TempDir() {
  const fs::path tmp = fs::temp_directory_path() / ("gouge_homogenize_e2e_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  return tmp;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Result Gouge(const std::string& args) {
  const fs::path tmp = TempDir();
  const std::string cmd = std::string(GOUGE_BINARY) + " " + args + " > " + (tmp / "out").string() + " 2> " +
                          (tmp / "err").string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(tmp / "out"), Slurp(tmp / "err")};
}

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

// CSV column by name (first line names, second units, then rows).
std::vector<double> CsvColumn(const fs::path& path, const std::string& name) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream h(line);
  for (std::string f; std::getline(h, f, ',');) names.push_back(f);
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  const auto col = static_cast<std::size_t>(it - names.begin());
  std::getline(in, line);  // units
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::stringstream r(line);
    std::string f;
    for (std::size_t k = 0; k <= col; ++k) std::getline(r, f, ',');
    v.push_back(std::strtod(f.c_str(), nullptr));
  }
  return v;
}

TEST(HomogenizeE2e, TinyRunClosesPlateForceEnergyAndMassChecks) {
  const fs::path run = TempDir() / "tiny";
  const Result r0 = Gouge("run " + std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml --out " + run.string() +
                          " --force --quiet");
  ASSERT_EQ(r0.code, 0) << r0.err;
  const Result r = Gouge("homogenize " + run.string());
  // 0: every check passed; 1: some check failed (the tiny stage of strain 0.3 may have no steady
  // state); never an input error.
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.code << r.err;
  EXPECT_NE(r.out.find("stage 1"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("snapshots read 31/31"), std::string::npos) << r.err;  // 30 in shear + end of compaction

  const nlohmann::json checks = nlohmann::json::parse(Slurp(run / "homogenize_checks.json"));
  ASSERT_EQ(checks["stages"].size(), 1u);
  const nlohmann::json& c = checks["stages"][0];
  EXPECT_EQ(c["stage"], 1);
  // C1 within 2 % (docs/theory/homogenization.md#consistency-checks), averaged over the snapshots of the steady window.
  EXPECT_GE(c["c1"]["snapshots"].get<int>(), 5);
  EXPECT_LT(std::abs(c["c1"]["shear_mismatch"].get<double>()), 0.02) << c.dump();
  EXPECT_LT(std::abs(c["c1"]["normal_mismatch"].get<double>()), 0.02) << c.dump();
  // C5 within 1 % over the steady window and over the whole stage.
  EXPECT_LT(std::abs(c["energy_steady"]["relative_residual"].get<double>()), 0.01) << c.dump();
  EXPECT_LT(std::abs(c["energy_stage"]["relative_residual"].get<double>()), 0.01) << c.dump();
  EXPECT_GT(c["energy_stage"]["plate_work"].get<double>(), 0.0);
  // Per-snapshot identities (C2, C3 round-off; C4 exact through the CDF).
  EXPECT_LT(c["identities"]["c2"].get<double>(), 1e-9);
  EXPECT_LT(c["identities"]["c3"].get<double>(), 1e-9);
  EXPECT_LT(c["identities"]["c4"].get<double>(), 1e-9);
  // Fractions sum to one.
  const auto& f = c["dissipation_fractions"];
  EXPECT_NEAR(f["sliding"].get<double>() + f["rolling_plastic"].get<double>() + f["rolling_viscous"].get<double>() +
                  f["normal_viscous"].get<double>() + f["tangential_viscous"].get<double>(),
              1.0, 1e-12);

  // C4 again, independently: trapezoid of the written steady-mean density times A against the grain mass.
  const fs::path csv = run / "profiles" / "stage_1.csv";
  ASSERT_TRUE(fs::exists(csv));
  const std::vector<double> y = CsvColumn(csv, "y"), rho = CsvColumn(csv, "rho");
  ASSERT_GT(y.size(), 20u);
  double integral = 0.0;
  for (std::size_t i = 1; i < y.size(); ++i) integral += 0.5 * (rho[i] + rho[i - 1]) * (y[i] - y[i - 1]);
  const auto names = gouge::dem::ListSnapshots(run.string());
  const gouge::dem::Snapshot last = gouge::dem::ReadSnapshot(run.string(), names.back());
  double mass = 0.0;
  for (double m : last.particles.mass) mass += m;
  EXPECT_NEAR(integral * last.area() / mass, 1.0, 1e-4);
  // Full non-symmetric stress, couple stress and their SE are written.
  for (const char* col : {"sigma_xy", "sigma_yx", "sigma_xy_se", "mu_zy", "micro_rotation_rate_z",
                          "macro_rotation_rate_z", "relative_rotation_rate_z", "curvature_rate_zy", "nu"}) {
    EXPECT_EQ(CsvColumn(csv, col).size(), y.size()) << col;
  }
  EXPECT_TRUE(fs::exists(run / "profiles" / "stage_1_window.csv"));
  // Steady shear stress is negative (tension positive, tau = -sigma_xy > 0) in the bulk.
  const std::vector<double> sxy = CsvColumn(csv, "sigma_xy");
  EXPECT_LT(sxy[sxy.size() / 2], 0.0);

  // run.h5: /profiles/stage_1 with one dataset per field and its SE.
  const hid_t h5 = H5Fopen((run / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  for (const char* ds : {"profiles/stage_1/sigma", "profiles/stage_1/sigma_se", "profiles/stage_1/mu",
                         "profiles/stage_1/y", "profiles/stage_1/window/delta_theta"}) {
    EXPECT_GT(H5Lexists(h5, ds, H5P_DEFAULT), 0) << ds;
  }
  H5Fclose(h5);

  // params.json as the Cosserat side reads it.
  const gouge::homogenize::ParameterSet p = gouge::homogenize::ReadParams((run / "params.json").string());
  const auto& mu = p.Get("mu_ss");
  EXPECT_GT(mu.value, 0.2);  // sheared rough grains at mu_p = 0.5, mu_r = 0.5
  EXPECT_LT(mu.value, 1.0);
  if (c["steady"]["found"].get<bool>()) {
    EXPECT_GT(mu.standard_error, 0.0);
  } else {  // no error bar on a stage that is not steady, and the method says so
    EXPECT_FALSE(mu.standard_error > 0.0) << mu.standard_error;
    EXPECT_NE(mu.provenance.method.find("NOT STEADY"), std::string::npos) << mu.provenance.method;
  }
  // One definition: the run summary states the stage's friction exactly as homogenize does.
  const std::string tag = "stage 1 mu_ss: ";
  const auto at = r0.out.find(tag);
  ASSERT_NE(at, std::string::npos) << r0.out;
  const std::string stated = r0.out.substr(at + tag.size(), r0.out.find('\n', at) - at - tag.size());
  EXPECT_NE(r.out.find("mu_ss = " + stated), std::string::npos) << stated << "\n" << r.out;
  EXPECT_EQ(c["mu_ss"]["text"].get<std::string>(), stated);
  EXPECT_EQ(mu.provenance.stage, 1);
  EXPECT_EQ(mu.provenance.seeds, std::vector<int>{12345});
  for (const char* key : {"t_b", "G", "K", "K0_x", "K0_z", "G_voigt", "Gc", "M_std", "chi_r", "zeta_r", "beta_peak"}) {
    EXPECT_TRUE(p.Has(key)) << key;
  }
  EXPECT_EQ(p.Get("K0_x").provenance.stage, 0);  // from the end of compaction
  EXPECT_GT(p.Get("t_b").value, 0.0);
  EXPECT_LT(p.Get("t_b").value, last.y_top - last.y_bottom);

  // Ensemble path: a copy of the run under another seed is the same scene; identical data give a
  // zero spread between seeds. Runs of the same seed are refused.
  const fs::path twin = TempDir() / "twin";
  fs::remove_all(twin);
  fs::copy(run, twin, fs::copy_options::recursive);
  {
    std::string scene = Slurp(twin / "scene.toml");
    const auto pos = scene.find("seed = 12345");
    ASSERT_NE(pos, std::string::npos);
    scene.replace(pos, 12, "seed = 54321");
    std::ofstream(twin / "scene.toml") << scene;
    // each snapshot records the hash of the scene it was written with: the twin's are restamped with
    // the edited scene's, as a run of that scene would have written them
    const std::uint64_t hash = gouge::dem::HashText(scene);
    for (const auto& e : fs::directory_iterator(twin / "snapshots")) {
      const hid_t file = H5Fopen(e.path().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      ASSERT_GE(file, 0) << e.path();
      const hid_t a = H5Aopen(file, "scene_hash", H5P_DEFAULT);
      ASSERT_GE(a, 0) << e.path();
      EXPECT_GE(H5Awrite(a, H5T_NATIVE_UINT64, &hash), 0);
      H5Aclose(a);
      H5Fclose(file);
    }
  }
  Result en = Gouge("homogenize " + run.string() + " " + twin.string() + " --quiet");
  ASSERT_TRUE(en.code == 0 || en.code == 1) << en.err;
  const gouge::homogenize::ParameterSet ens = gouge::homogenize::ReadParams((run / "params_ensemble.json").string());
  EXPECT_EQ(ens.Get("mu_ss").provenance.seeds, (std::vector<int>{12345, 54321}));
  EXPECT_EQ(ens.Get("mu_ss").provenance.runs.size(), 2u);
  EXPECT_NEAR(ens.Get("mu_ss").value, mu.value, 1e-12);
  EXPECT_NEAR(ens.Get("mu_ss").standard_error, 0.0, 1e-12);
  en = Gouge("homogenize " + run.string() + " " + run.string() + " --quiet");
  EXPECT_EQ(en.code, 2);
  EXPECT_NE(en.err.find("different seeds"), std::string::npos) << en.err;

  // Bad input on this real run: one line naming the argument or file, exit code 2.
  Result e = Gouge("homogenize " + run.string() + " --stage 7");
  EXPECT_EQ(e.code, 2);
  EXPECT_EQ(Lines(e.err), 1) << e.err;
  EXPECT_NE(e.err.find("--stage = 7"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("shear stage"), std::string::npos) << e.err;
  e = Gouge("homogenize " + run.string() + " --stage 0");  // the compress stage
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--stage = 0"), std::string::npos) << e.err;

  const fs::path broken = TempDir() / "broken";
  fs::remove_all(broken);
  fs::copy(run, broken, fs::copy_options::recursive);
  const fs::path victim = broken / "snapshots" / (names[3] + ".h5");
  fs::resize_file(victim, 100);
  e = Gouge("homogenize " + broken.string() + " --quiet");
  EXPECT_EQ(e.code, 2);
  EXPECT_EQ(Lines(e.err), 1) << e.err;
  EXPECT_NE(e.err.find(victim.string()), std::string::npos) << e.err;

  fs::remove_all(broken / "snapshots");
  e = Gouge("homogenize " + broken.string() + " --quiet");
  EXPECT_EQ(e.code, 2);
  EXPECT_EQ(Lines(e.err), 1) << e.err;
  EXPECT_NE(e.err.find("snapshot"), std::string::npos) << e.err;
  fs::remove_all(TempDir());
}

TEST(HomogenizeE2e, MissingRunDirIsOneLineExitTwo) {
  const Result e = Gouge("homogenize /nonexistent/gouge_run_folder");
  EXPECT_EQ(e.code, 2);
  EXPECT_EQ(Lines(e.err), 1) << e.err;
  EXPECT_NE(e.err.find("RUN_DIR = /nonexistent/gouge_run_folder"), std::string::npos) << e.err;
}

}  // namespace
