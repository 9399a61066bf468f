// The `gouge` command line: exit codes, one-line errors naming file and key, nothing overwritten.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string err;
  std::string out;
};

Result Gouge(const std::string& args) {
  // ctest runs the tests of this file in parallel processes: one folder per process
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
  const fs::path p = fs::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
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

// Bad command lines and bad files around the scene: each exits with code 2, one line
// naming the file or argument, the value and what is allowed, and writes nothing (an existing
// folder is left as it was).
struct BadCommand {
  const char* name;
  // builds the arguments in a fresh folder `dir` (the case's own); returns the argument string
  std::function<std::string(const fs::path& dir)> setup;
  std::vector<std::string> expect;  // substrings of the one-line error
  const char* untouched = "";       // a file (relative to dir) that must keep its content "precious"
  const char* absent = "out";       // a path (relative to dir) that must not exist afterwards
};

std::string TinyText(const std::string& from = "", const std::string& to = "") {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  if (!from.empty()) text.replace(text.find(from), from.size(), to);
  return text;
}

fs::path Put(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

class BadCommandLine : public ::testing::TestWithParam<BadCommand> {};

TEST_P(BadCommandLine, ExitsWithCodeTwoOneLineAndWritesNothing) {
  const BadCommand& c = GetParam();
  const fs::path dir = fs::temp_directory_path() / ("gouge_badcmd_" + std::to_string(::getpid()) + "_" +
                                                    ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string args = c.setup(dir);
  for (std::size_t pos; (pos = args.find("@")) != std::string::npos;) args.replace(pos, 1, dir.string());
  const Result r = Gouge(args);
  EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const auto& e : c.expect) {
    std::string want = e;
    for (std::size_t pos; (pos = want.find("@")) != std::string::npos;) want.replace(pos, 1, dir.string());
    EXPECT_NE(r.err.find(want), std::string::npos) << "'" << want << "' not in: " << r.err;
  }
  if (*c.untouched) {
    std::ifstream in(dir / c.untouched);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "precious") << c.untouched << " was changed";
  }
  if (*c.absent) {
    EXPECT_FALSE(fs::exists(dir / c.absent)) << c.absent << " was written";
  }
  fs::remove_all(dir);
}

// a run folder with a restart file: tiny's scene, stopped after a few steps
std::string SmallRunFolder(const fs::path& dir) {
  const fs::path scene = Put(dir / "tiny.toml", TinyText());
  const Result r = Gouge("run " + scene.string() + " --out " + (dir / "run").string() + " --quiet --max-steps 20");
  EXPECT_EQ(r.code, 0) << r.err;
  return (dir / "run").string();
}

INSTANTIATE_TEST_SUITE_P(
    Cli, BadCommandLine,
    ::testing::Values(
        BadCommand{"missing_scene_file", [](const fs::path&) { return std::string("run @/none.toml --out @/out"); },
                   {"@/none.toml", "no such file"}},
        BadCommand{"scene_is_a_folder",
                   [](const fs::path& d) {
                     fs::create_directories(d / "scene.toml");
                     return std::string("run @/scene.toml --out @/out");
                   },
                   {"@/scene.toml", "is a folder"}},
        BadCommand{"unreadable_scene_file",
                   [](const fs::path& d) {
                     // root reads any file whatever its mode: then a file that nobody can open for
                     // reading stands in for it (a UNIX socket: open() fails with ENXIO)
                     if (::geteuid() != 0) {
                       Put(d / "locked.toml", TinyText());
                       fs::permissions(d / "locked.toml", fs::perms::none);
                     } else {
                       const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
                       sockaddr_un addr{};
                       addr.sun_family = AF_UNIX;
                       std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", (d / "locked.toml").c_str());
                       EXPECT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
                       ::close(fd);
                     }
                     return std::string("run @/locked.toml --out @/out");
                   },
                   {"@/locked.toml", "cannot be read"}},
        BadCommand{"output_folder_not_writable",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText());
                     Put(d / "plain_file", "precious\n");
                     return std::string("run @/tiny.toml --out @/plain_file/run --quiet");
                   },
                   {"--out", "@/plain_file/run"}, "plain_file", "plain_file/run"},
        BadCommand{"output_folder_in_proc",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText());
                     return std::string("run @/tiny.toml --out /proc/gouge_not_here --quiet");
                   },
                   {"--out", "/proc/gouge_not_here", "cannot create the run folder"}},
        BadCommand{"existing_run_folder_without_force",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText());
                     fs::create_directories(d / "run");
                     Put(d / "run" / "timeseries.csv", "precious\n");
                     return std::string("run @/tiny.toml --out @/run --quiet");
                   },
                   {"--out", "@/run", "--force"}, "run/timeseries.csv", "run/scene.toml"},
        BadCommand{"params_json_missing_a_field",
                   [](const fs::path& d) {
                     std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/cosserat/example_params.json");
                     std::stringstream s;
                     s << in.rdbuf();
                     std::string text = s.str();
                     const auto a = text.find("\"G\":");
                     text.erase(a, text.find('\n', a) + 1 - a);
                     Put(d / "params.json", text);
                     return std::string("cosserat @/params.json --out @/out");
                   },
                   {"@/params.json", "G", "(missing)"}},
        BadCommand{"restart_from_another_scene_version",
                   [](const fs::path& d) {
                     const std::string run = SmallRunFolder(d);
                     // the scene in the folder was edited after the restart was written
                     std::ifstream in(run + "/scene.toml");
                     std::stringstream s;
                     s << in.rdbuf();
                     std::string text = s.str();
                     text.replace(text.find("seed = 12345"), 12, "seed = 54321");
                     Put(run + "/scene.toml", text);
                     Put(run + "/precious.txt", "precious\n");
                     return "run --resume " + run + " --quiet";
                   },
                   {"restart", "scene"}, "run/precious.txt", "out"},
        BadCommand{"resume_without_restart",
                   [](const fs::path& d) {
                     fs::create_directories(d / "run");
                     Put(d / "run" / "scene.toml", TinyText());
                     return std::string("run --resume @/run --quiet");
                   },
                   {"--resume", "no restart file"}},
        BadCommand{"resume_and_scene_together",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText());
                     return std::string("run @/tiny.toml --resume @/run");
                   },
                   {"--resume", "not both"}},
        BadCommand{"run_without_out", [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText());
                     return std::string("run @/tiny.toml");
                   },
                   {"--out", "(missing)"}},
        BadCommand{"unknown_option", [](const fs::path&) { return std::string("run --frobnicate"); },
                   {"frobnicate"}},
        BadCommand{"threads_out_of_range",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText());
                     return std::string("run @/tiny.toml --out @/out --threads 0");
                   },
                   {"--threads"}},
        BadCommand{"dashpot_scheme_unknown",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText("dt_rayleigh_fraction = 0.2",
                                                  "dt_rayleigh_fraction = 0.2\nrolling_dashpot = \"semi\""));
                     return std::string("check @/tiny.toml --no-estimate");
                   },
                   {"@/tiny.toml", "time.rolling_dashpot", "semi", "explicit,stable,implicit"}},
        BadCommand{"guard_threshold_negative",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText("[output]", "[guards]\nmax_spin_ratio = -1\n\n[output]"));
                     return std::string("run @/tiny.toml --out @/out");
                   },
                   {"@/tiny.toml", "guards.max_spin_ratio", "-1", "(0, inf)"}},
        BadCommand{"guard_switch_wrong_type",
                   [](const fs::path& d) {
                     Put(d / "tiny.toml", TinyText("[output]", "[guards]\nstop_on_guard = \"yes\"\n\n[output]"));
                     return std::string("run @/tiny.toml --out @/out");
                   },
                   {"@/tiny.toml", "guards.stop_on_guard", "wrong type"}}),
    [](const ::testing::TestParamInfo<BadCommand>& param_info) { return std::string(param_info.param.name); });

}  // namespace
