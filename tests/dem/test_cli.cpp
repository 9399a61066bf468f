// The `gouge` command line: exit codes, one-line errors naming file and key, nothing overwritten.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string err;
  std::string out;
};

Result Gouge(const std::string& args) {
  // one folder per test process: CTest runs the tests of this file in parallel
  const fs::path tmp = fs::temp_directory_path() / ("gouge_cli_test_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const std::string cmd = std::string(GOUGE_BINARY) + " " + args + " > " + (tmp / "out").string() + " 2> " +
                          (tmp / "err").string();
  const int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(tmp / "err"), slurp(tmp / "out")};
}

fs::path WriteScene(const std::string& name, const std::string& from, const std::string& to) {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  if (!from.empty()) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    text.replace(pos, from.size(), to);
  }
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(Cli, BadSceneExitsWithCodeTwoAndOneLineNamingFileAndKey) {
  const fs::path p = WriteScene("gouge_bad_scene.toml", "poisson_ratio = 0.3", "poisson_ratio = 0.6");
  const fs::path out = fs::temp_directory_path() / "gouge_bad_scene_out";
  fs::remove_all(out);
  const Result r = Gouge("run " + p.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(p.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("material.poisson_ratio"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("[0, 0.5)"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing may be written for a bad scene";
}

TEST(Cli, MissingSceneFileExitsWithCodeTwo) {
  const Result r = Gouge("check /nonexistent/dir/scene.toml --no-estimate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no such file"), std::string::npos) << r.err;
}

TEST(Cli, ExistingRunFolderIsNotOverwrittenWithoutForce) {
  const fs::path out = fs::temp_directory_path() / "gouge_existing_run";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "timeseries.csv") << "precious\n";
  const fs::path p = WriteScene("gouge_ok_scene.toml", "", "");
  const Result r = Gouge("run " + p.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  std::ifstream in(out / "timeseries.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "precious");
}

TEST(Cli, UnknownArgumentExitsWithCodeTwo) {
  const Result r = Gouge("run --frobnicate");
  EXPECT_EQ(r.code, 2);
}

TEST(Cli, CheckPrintsTheDerivedNumbers) {
  const fs::path p = WriteScene("gouge_ok_scene2.toml", "", "");
  const Result r = Gouge("check " + p.string() + " --estimate-steps 20");
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* s : {"Rayleigh step", "kappa", "inertial number", "steps", "predicted wall time", "scene OK"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  }
}

TEST(Cli, RunWritesTheRunFolderAndASummary) {
  const fs::path p = WriteScene("gouge_short_scene.toml", "strain = 0.3", "strain = 0.02");
  const fs::path out = fs::temp_directory_path() / "gouge_cli_run";
  fs::remove_all(out);
  const Result r = Gouge("run " + p.string() + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("gouge run summary"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "scene.toml"));
  fs::remove_all(out);
}

}  // namespace
