// The `gouge` command line on hostile input and damaged run folders: every case exits with code 2 and
// one line naming the file, in bounded time, and nothing already written is lost.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string err;
  double seconds;
};

fs::path Work() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("gouge_hostile_cli_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// gouge with a time limit (coreutils timeout: 124 when it had to stop it)
Result Gouge(const std::string& args, int limit_seconds = 120) {
  const fs::path err = Work() / "err";
  const std::string cmd = "timeout " + std::to_string(limit_seconds) + " " + std::string(GOUGE_BINARY) + " " + args +
                          " > /dev/null 2> " + err.string();
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(err), s};
}

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path p = Work() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string Tiny(const std::string& from = "", const std::string& to = "") {
  std::string text = Slurp(fs::path(GOUGE_SOURCE_DIR) / "data/scenes/tiny.toml");
  if (!from.empty()) {
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
  }
  return text;
}

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

void ExpectRefused(const Result& r, const std::string& says, const std::string& what) {
  EXPECT_EQ(r.code, 2) << what << ": " << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << what << ": " << r.err;
  // one error line (homogenize prints its progress lines before it)
  int errors = 0;
  std::stringstream lines(r.err);
  for (std::string line; std::getline(lines, line);) errors += line.rfind("gouge: ", 0) == 0;
  EXPECT_EQ(errors, 1) << what << ": " << r.err;
}

TEST(HostileCli, NestedAndUnboundedInputIsRefusedByEveryCommand) {
  std::string nested = "a = ";
  nested += Repeat("[", 10000);
  nested += Repeat("]", 10000);
  const fs::path n = Write("n.toml", nested);
  std::string inline_tables = "a = ";
  inline_tables += Repeat("{b = [\n", 5000);
  inline_tables += "1";
  inline_tables += Repeat("]}\n", 5000);
  const fs::path t = Write("t.toml", inline_tables);
  ExpectRefused(Gouge("check " + n.string()), "n.toml", "check, nested arrays");
  ExpectRefused(Gouge("check " + t.string()), "nested deeper than 64", "check, nested inline tables");
  ExpectRefused(Gouge("run " + t.string() + " --out " + (Work() / "never").string()), "nested deeper", "run");
  EXPECT_FALSE(fs::exists(Work() / "never"));
  std::string study = "[study]\nbase = \"t.toml\"\n";
  ExpectRefused(Gouge("study " + Write("s.toml", study).string() + " --dry-run --out " + (Work() / "study_out").string()), "nested deeper", "study base");
  ExpectRefused(Gouge("check /dev/zero"), "at most 256 KiB", "/dev/zero");
  std::string params = "{\"G\": ";
  params += Repeat("[", 100000);
  params += Repeat("]", 100000);
  params += "}";
  const Result c = Gouge("cosserat " + Write("deep.json", params).string() + " --out " + (Work() / "cs").string());
  ExpectRefused(c, "nested deeper than 64", "cosserat params.json");
}

TEST(HostileCli, WhatCheckAcceptsRunCanRun) {
  // the small grain: check refuses what run would crash on, and both say the same
  const fs::path small = Write("small.toml", Tiny("radii_mm = [0.2, 0.15, 0.1]", "radii_mm = [0.2, 0.15, 1e-4]"));
  ExpectRefused(Gouge("check --no-estimate " + small.string()), "neighbour grid", "check, small grain");
  ExpectRefused(Gouge("run " + small.string() + " --out " + (Work() / "small").string()), "neighbour grid",
                "run, small grain");
  for (const auto& [from, to, says] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"youngs_modulus_gpa = 70.0", "youngs_modulus = 1e-300", "Rayleigh time step is inf"},
           {"youngs_modulus_gpa = 70.0", "youngs_modulus = 1e308", "Hertz contact"},
           {"lx_mm = 2.0", "lx = 1e308", "neighbour grid"},
           {"lx_mm = 2.0", "lx_mm = 2.0e6", "neighbour grid"},
           {"count = 400", "count = 1", "too few grains for a layer"},
           {"density = 2.0e8", "density = 1.7e308", "grain mass"},
           {"rolling_friction = 0.5", "rolling_friction = 1e-200", "rolling stiffness"}}) {
    const fs::path p = Write("x.toml", Tiny(from, to));
    const Result r = Gouge("check --no-estimate " + p.string(), 60);
    ExpectRefused(r, says, to);
    EXPECT_LT(r.seconds, 30.0) << to;
    const Result d = Gouge("study " + Write("sx.toml", "[study]\nbase = \"x.toml\"\n").string() + " --dry-run --out " + (Work() / "study_out").string(), 60);
    ExpectRefused(d, says, "study --dry-run " + to);
  }
}

TEST(HostileCli, StudySizeIsCappedBeforePlanning) {
  std::string s = "[study]\nbase = \"";
  s += (fs::path(GOUGE_SOURCE_DIR) / "data/scenes/tiny.toml").string();
  s += "\"\n";
  const std::vector<std::pair<std::string, std::string>> axes = {
      {"material.friction", "0.1, 0.2, 0.3, 0.4"},          {"material.rolling_friction", "0.1, 0.2, 0.3, 0.4"},
      {"material.rolling_damping", "0.1, 0.2, 0.3, 0.4"},   {"material.poisson_ratio", "0.1, 0.2, 0.25, 0.3"},
      {"material.density", "1e8, 2e8, 3e8, 4e8"},           {"output.timeseries_strain", "0.002, 0.003, 0.004, 0.005"},
      {"output.snapshot_strain", "0.01, 0.02, 0.03, 0.04"}, {"time.dt_rayleigh_fraction", "0.1, 0.15, 0.2, 0.25"},
      {"stages.1.strain", "0.1, 0.2, 0.3, 0.4"},            {"neighbor.skin", "2e-5, 3e-5, 4e-5, 5e-5"}};
  for (std::size_t a = 0; a < axes.size(); ++a) {
    s += "\n[[axes]]\nlabel = \"a" + std::to_string(a) + "\"\nkey = \"" + axes[a].first + "\"\nvalues = [" +
         axes[a].second + "]\n";
  }
  const Result r = Gouge("study " + Write("big_study.toml", s).string() + " --dry-run --out " + (Work() / "study_out").string(), 60);
  ExpectRefused(r, "1.04858e+06 runs", "10 axes x 4 values");
  EXPECT_LT(r.seconds, 10.0);
}

TEST(HostileCli, ForceKeepsTheEarlierRunUntilTheNewOneHasStarted) {
  const fs::path out = Work() / "earlier";
  ASSERT_EQ(Gouge("run " + Write("tiny.toml", Tiny()).string() + " --out " + out.string() + " --max-steps 600").code, 0);
  const std::string before = Slurp(out / "timeseries.csv") + Slurp(out / "run.id");
  ASSERT_FALSE(before.empty());
  // passes validation, fails at run time (grains leave the gap within a few hundred steps)
  const fs::path unstable =
      Write("unstable.toml", Tiny("dt_rayleigh_fraction = 0.2", "dt_rayleigh_fraction = 2\nallow_unstable = true"));
  const Result r = Gouge("run " + unstable.string() + " --out " + out.string() + " --force", 300);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("gouge: the run failed: step "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("is back in"), std::string::npos) << r.err;
  EXPECT_EQ(Slurp(out / "timeseries.csv") + Slurp(out / "run.id"), before) << "the earlier run was changed";
  EXPECT_TRUE(fs::exists(out / "restart" / "latest.restart"));
  EXPECT_FALSE(fs::exists(out / ".replaced"));
  // a scene that cannot start leaves the folder as it was, too
  ExpectRefused(Gouge("run " + Write("one.toml", Tiny("count = 400", "count = 1")).string() + " --out " + out.string() +
                      " --force"),
                "too few grains", "--force, count = 1");
  EXPECT_EQ(Slurp(out / "timeseries.csv") + Slurp(out / "run.id"), before);
  // a good run replaces it, and the earlier one is gone once the new one has written a restart
  ASSERT_EQ(Gouge("run " + (Work() / "tiny.toml").string() + " --out " + out.string() + " --force --max-steps 600").code, 0);
  EXPECT_NE(Slurp(out / "run.id"), before.substr(before.size() - Slurp(out / "run.id").size()));
  EXPECT_FALSE(fs::exists(out / ".replaced"));
}

TEST(HostileCli, RunThatBlowsUpExitsWithTwoAndKeepsItsLastGoodState) {
  // passes validation (allow_unstable), blows up in a few hundred steps: a grain leaves the gap
  const fs::path unstable =
      Write("blows_up.toml", Tiny("dt_rayleigh_fraction = 0.2", "dt_rayleigh_fraction = 2\nallow_unstable = true"));
  const fs::path out = Work() / "blows_up";
  const Result r = Gouge("run " + unstable.string() + " --out " + out.string() + " --quiet", 300);
  ExpectRefused(r, "the run failed: step ", "a run that blows up");
  EXPECT_NE(r.err.find("lower time.dt"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out / "restart" / "failed.restart"));
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
}

TEST(HostileCli, DamagedOrForeignRestartIsRefused) {
  const fs::path tiny = Write("tiny.toml", Tiny());
  const fs::path a = Work() / "a", b = Work() / "b";
  ASSERT_EQ(Gouge("run " + tiny.string() + " --out " + a.string() + " --max-steps 800").code, 0);
  ASSERT_EQ(Gouge("run " + tiny.string() + " --out " + b.string() + " --max-steps 1200").code, 0);
  // one byte 0x00 -> 0x02 in the neighbour-list part of the file (its second half)
  const fs::path latest = a / "restart" / "latest.restart";
  const std::string good = Slurp(latest);
  std::string bad = good;
  std::size_t i = bad.size() * 3 / 4;
  while (i < bad.size() && bad[i] != 0) ++i;
  ASSERT_LT(i, bad.size());
  bad[i] = 2;
  std::ofstream(latest, std::ios::binary | std::ios::trunc) << bad;
  ExpectRefused(Gouge("run --resume " + a.string()), "checksum", "flipped byte");
  // a restart of another run folder of the same scene
  fs::copy_file(b / "restart" / "latest.restart", latest, fs::copy_options::overwrite_existing);
  ExpectRefused(Gouge("run --resume " + a.string()), "copied from another run folder", "foreign restart");
  std::ofstream(latest, std::ios::binary | std::ios::trunc) << good;
  EXPECT_EQ(Gouge("run --resume " + a.string() + " --max-steps 1000").code, 0);
}

TEST(HostileCli, CosseratOptionsAreUsedOrRefused) {
  const std::string params = (fs::path(GOUGE_SOURCE_DIR) / "data/cosserat/example_params.json").string();
  for (const std::string opt : {"--strain-max nan", "--strain-max -1", "--strain-max 0", "--dgamma 0", "--dgamma nan"}) {
    const Result r = Gouge("cosserat " + params + " --out " + (Work() / "cs").string() + " " + opt);
    ExpectRefused(r, opt.substr(0, opt.find(' ')), opt);
  }
  std::string text = Slurp(params);
  const std::string r_line = "\"R\":          {\"value\": 1.0e-4,";
  ASSERT_NE(text.find(r_line), std::string::npos);
  std::string twice = text;
  twice.insert(twice.find(r_line), "\"R\": {\"value\": 2.0e-4},\n  ");
  ExpectRefused(Gouge("cosserat " + Write("twice.json", twice).string() + " --out " + (Work() / "cs").string()),
                "given twice", "duplicate key");
  std::string tiny_r = text;
  tiny_r.replace(tiny_r.find(r_line), r_line.size(), "\"R\":          {\"value\": 1.0e-300,");
  ExpectRefused(Gouge("cosserat " + Write("tiny_r.json", tiny_r).string() + " --out " + (Work() / "cs").string()),
                "R = 1e-300", "R = 1e-300");
}

}  // namespace

namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) out.push_back(line);
  return out;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(HostileCli, HomogenizeRefusesADamagedRunFolder) {
  const fs::path run = Work() / "h";
  ASSERT_EQ(Gouge("run " + Write("short.toml", Tiny("strain = 0.3", "strain = 0.1")).string() + " --out " + run.string(),
                  300)
                .code,
            0);
  const std::vector<std::string> rows = Lines(Slurp(run / "timeseries.csv"));
  ASSERT_GT(rows.size(), 20u);
  auto damaged = [&](const std::string& name) {
    const fs::path d = Work() / name;
    fs::remove_all(d);
    fs::copy(run, d, fs::copy_options::recursive);
    return d;
  };
  {
    const fs::path d = damaged("cut");
    std::vector<std::string> cut(rows.begin(), rows.end() - 5);
    std::ofstream(d / "timeseries.csv") << Join(cut);
    ExpectRefused(Gouge("homogenize " + d.string()), "the run stopped in it", "timeseries cut inside a stage");
  }
  {
    const fs::path d = damaged("shuffled");
    std::vector<std::string> s = rows;
    std::swap(s[10], s[14]);
    std::ofstream(d / "timeseries.csv") << Join(s);
    ExpectRefused(Gouge("homogenize " + d.string()), "steps that increase", "shuffled rows");
  }
  {
    const fs::path d = damaged("nan");
    std::vector<std::string> s = rows;
    const std::size_t cols = static_cast<std::size_t>(std::count(rows[0].begin(), rows[0].end(), ',')) + 1;
    std::string all_nan = "nan";
    for (std::size_t c = 1; c < cols; ++c) all_nan += ",nan";
    s[s.size() - 3] = all_nan;
    std::ofstream(d / "timeseries.csv") << Join(s);
    ExpectRefused(Gouge("homogenize " + d.string()), "finite values in every column", "an all-NaN row");
    EXPECT_FALSE(fs::exists(d / "params.json"));
  }
  {
    const fs::path d = damaged("deleted");
    ASSERT_TRUE(fs::remove(d / "snapshots" / "000002.h5"));
    ExpectRefused(Gouge("homogenize " + d.string()), "000002.h5 expected here", "a deleted snapshot");
  }
  {
    // two damaged stretches of 64 bytes in a snapshot's data: a chunk fails its checksum on reading
    const fs::path d = damaged("flipped");
    const fs::path snap = d / "snapshots" / "000001.h5";
    std::string bytes = Slurp(snap);
    ASSERT_GT(bytes.size(), 4096u);
    for (const std::size_t at : {bytes.size() * 3 / 10, bytes.size() * 4 / 10}) {
      for (std::size_t i = at; i < at + 64; ++i) bytes[i] = static_cast<char>(bytes[i] ^ 0x10);
    }
    std::ofstream(snap, std::ios::binary | std::ios::trunc) << bytes;
    ExpectRefused(Gouge("homogenize " + d.string()), "000001.h5", "a flipped byte in a snapshot");
  }
  {
    const fs::path d = damaged("duplicated");
    std::size_t n = 0;
    while (fs::exists(d / "snapshots" / (std::string(n < 10 ? "00000" : "0000") + std::to_string(n) + ".h5"))) ++n;
    ASSERT_GT(n, 3u);
    const std::string next = std::string(n < 10 ? "00000" : "0000") + std::to_string(n) + ".h5";
    fs::copy_file(d / "snapshots" / "000002.h5", d / "snapshots" / next);
    ExpectRefused(Gouge("homogenize " + d.string()), "the run wrote this snapshot as 000002.h5", "a duplicated snapshot");
  }
  {
    // the snapshots of another run: as the folder's run.id sees them, a folder whose id is not theirs
    const fs::path d = damaged("foreign");
    std::ofstream(d / "run.id", std::ios::trunc) << "0123456789abcdef\n";
    ExpectRefused(Gouge("homogenize " + d.string()), "copied in from another run folder", "snapshots of another run");
  }
  {
    const fs::path d = damaged("renamed");
    fs::rename(d / "snapshots" / "000001.h5", d / "snapshots" / "tmp.h5.x");
    fs::rename(d / "snapshots" / "000002.h5", d / "snapshots" / "000001.h5");
    fs::rename(d / "snapshots" / "tmp.h5.x", d / "snapshots" / "000002.h5");
    ExpectRefused(Gouge("homogenize " + d.string()), "the run wrote this snapshot as 000002.h5", "two snapshots swapped");
  }
  {
    const fs::path d = damaged("scene_edited");
    std::ofstream(d / "scene.toml", std::ios::app) << "# edited\n";
    ExpectRefused(Gouge("homogenize " + d.string()), "scene_hash", "scene.toml changed after the run");
  }
}

}  // namespace
