// `gouge bench accuracy SCENE --out DIR`: what each accuracy-for-time trade costs on the user's own
// scene. One axis at a time is moved away from a reference (the scene, or the scene with --reference
// values): the time step (fraction of the Rayleigh step), the density scaling (as the inertial number
// of the analysed stage), the number of grains (through the layer width), the shear speed, the
// coarse-graining width (homogenize only, on the reference run) and the rolling-dashpot scheme. Every
// point is an ordinary run folder under DIR/points/ID (resumable: a finished point is not run again),
// homogenized like any run. Per point: the DEM wall time, and the error against the reference in the
// steady friction mu_ss (with the combined standard error, so that a difference below the noise is
// reported as "within noise"), in the normalised mean grain spin, the band thickness and the
// homogenized Cosserat parameters. Output: DIR/accuracy.csv, the one-screen table (DIR/summary.txt),
// and scripts/plots/accuracy.py's plots (error against wall time per axis with its Pareto front; the
// cheapest settings for --tolerance on mu).
//
// Wiring only; the numbers come from the run folders (params_stage_K.json, homogenize_checks.json,
// timeseries.csv, the restart header's wall times).
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml.hpp>

#include "apps/commands.h"
#include "common/toml_input.h"
#include "apps/shell.h"
#include "apps/point_runner.h"
#include "dem/restart.h"
#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/time_step.h"
#include "dem/writers/timeseries_reader.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string> kAxes = {"dt", "density", "grains", "speed", "cg_width", "dashpot"};
/// Homogenized Cosserat parameters whose error each point reports (params.json keys).
const std::vector<std::string> kParams = {"G", "Gc", "M_roll", "zeta_r", "mu_rho", "chi_r"};

std::string Num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "", "a readable scene file");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw InputError(path.string(), "", "", "a writable path");
  }
  fs::rename(tmp, path);
}

// ---- scene text edits ------------------------------------------------------------------------------
// The points are the user's scene text with a few keys replaced, so that every default derived from
// them (servo gains from the wave speed, integral time and max_time in steps, settle speed) follows
// the change as it would in a scene written by hand.

toml::table& Table(toml::value& root, const std::string& name) {
  toml::table& t = root.as_table();
  if (t.count(name) == 0 || !t.at(name).is_table()) t[name] = toml::table{};
  return t[name].as_table();
}

// Sets key in table t, removing every other spelling of it (unit-suffixed: lx_mm, velocity_um_per_s).
void SetKey(toml::table& t, const std::string& key, const toml::value& v) {
  for (auto it = t.begin(); it != t.end();) {
    if (it->first == key || it->first.rfind(key + "_", 0) == 0) it = t.erase(it);
    else ++it;
  }
  t[key] = v;
}

void EraseKey(toml::table& t, const std::string& key) {
  for (auto it = t.begin(); it != t.end();) {
    if (it->first == key || it->first.rfind(key + "_", 0) == 0) it = t.erase(it);
    else ++it;
  }
}

std::string Format(const toml::value& v) {
  std::ostringstream o;
  o << std::setprecision(17) << v;
  return o.str();
}

// ---- the reference and the points ------------------------------------------------------------------

/// Plate inertial number of stage k at the expected packed height (dem::PackedHeight, as gouge check).
double InertialNumber(const dem::Scene& s, int k) {
  const double h = dem::PackedHeight(s);
  const dem::StageSpec& st = s.stages[static_cast<std::size_t>(k)];
  return st.velocity / h * s.d50() * std::sqrt(s.material.density / st.normal_stress);
}

struct Point {
  std::string axis;
  std::string value_text;  ///< as shown: 0.2, 1e-3, 1200, explicit
  double value = kNaN;     ///< numeric axis value (NaN for the dashpot scheme)
  std::string id;          ///< folder name under points/
  bool reference = false;
  bool homogenize_only = false;  ///< cg_width: homogenize the reference run again
  double cg_width = 0.0;         ///< cg_width points: kernel width, m
  std::string scene_text;        ///< runs: the full scene text
  std::string note;              ///< e.g. "allow_unstable (dt above the hard limit)"
};

const char* AxisUnit(const std::string& axis) {
  if (axis == "dt") return "Rayleigh steps";
  if (axis == "density") return "inertial number I";
  if (axis == "grains") return "grains";
  if (axis == "speed") return "m/s (analysed stage)";
  if (axis == "cg_width") return "d50";
  return "scheme";
}

struct Reference {
  std::string text;  ///< the reference scene text (user scene + --reference, dt as a Rayleigh fraction)
  dem::Scene scene;
  int stage = 0;
  double dt_fraction = 0, inertial = 0, velocity = 0, cg_width_d50 = 0.5;
  int grains = 0;
  std::string dashpot = "explicit";
};

std::vector<double> ParseNumbers(const std::string& axis, const std::string& list) {
  std::vector<double> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.empty()) continue;
    try {
      std::size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(x) || x <= 0) throw std::invalid_argument(item);
      out.push_back(x);
    } catch (const std::exception&) {
      throw InputError("command line", "--values " + axis, item, "positive numbers separated by commas");
    }
  }
  return out;
}

// Applies one axis value to a scene text (user's units replaced by SI keys).
std::string ApplyAxis(const std::string& text, const std::string& source, const Reference& ref,
                      const std::string& axis, double value, const std::string& scheme, std::string* note,
                      bool scale_times = true) {
  toml::value root = ParseTomlText(text, source);
  if (axis == "dt") {
    toml::table& t = Table(root, "time");
    EraseKey(t, "dt");
    SetKey(t, "dt_rayleigh_fraction", value);
    if (value > dem::kRayleighHardLimit) {
      t["allow_unstable"] = true;
      *note = "allow_unstable: above the hard limit " + Num(dem::kRayleighHardLimit);
    }
  } else if (axis == "density") {
    const double rho = ref.scene.material.density * std::pow(value / ref.inertial, 2);
    SetKey(Table(root, "material"), "density", rho);
    *note = "density " + Num(rho) + " kg/m^3";
    // a point's compaction time limit given in seconds keeps the reference's length in the grains'
    // inertial time (sqrt(rho)), as the default (4e5 Rayleigh-based steps) does: heavier grains
    // settle more slowly (the reference itself keeps the scene's limit)
    const double f = std::sqrt(rho / ref.scene.material.density);
    toml::value& stages = root.as_table()["stages"];
    for (std::size_t k = 0; scale_times && stages.is_array() && k < stages.as_array().size(); ++k) {
      toml::table& st = stages.as_array()[k].as_table();
      if (st.count("max_time") && k < ref.scene.stages.size()) {
        st["max_time"] = ref.scene.stages[k].max_time * f;
        *note += "; compaction max_time " + Num(ref.scene.stages[k].max_time * f) + " s";
      }
    }
  } else if (axis == "grains") {
    const double f = value / ref.grains;
    double lx = ref.scene.lx * f;
    if (ref.scene.roughness == dem::Roughness::kSawtooth) {
      // whole teeth of the reference's sawtooth, so that the plates stay the same
      const double teeth = std::max(1.0, std::round(lx / ref.scene.tooth_width));
      lx = teeth * ref.scene.tooth_width;
      SetKey(Table(root, "plates"), "tooth_width", ref.scene.tooth_width);
      SetKey(Table(root, "plates"), "tooth_height", ref.scene.tooth_height);
    }
    const int count = static_cast<int>(std::lround(ref.grains * lx / ref.scene.lx));
    SetKey(Table(root, "box"), "lx", lx);
    SetKey(Table(root, "particles"), "count", static_cast<toml::integer>(count));
    *note = "lx " + Num(lx * 1e3) + " mm, " + std::to_string(count) + " grains";
  } else if (axis == "speed") {
    toml::array& stages = root.as_table()["stages"].as_array();
    for (std::size_t k = 0; k < stages.size() && k < ref.scene.stages.size(); ++k) {
      if (ref.scene.stages[k].type != dem::StageSpec::Type::kShear) continue;
      SetKey(stages[k].as_table(), "velocity", ref.scene.stages[k].velocity * value / ref.velocity);
    }
  } else if (axis == "dashpot") {
    // the scene key time.rolling_dashpot = "explicit" | "stable" | "implicit"
    SetKey(Table(root, "time"), "rolling_dashpot", scheme);
  }
  return Format(root);
}

std::string PointId(const std::string& axis, const std::string& value_text) { return axis + "=" + value_text; }

// ---- what a finished point holds -------------------------------------------------------------------

struct Measure {
  double value = kNaN, se = kNaN;
};

struct PointResult {
  std::string status = "ok";
  double wall = kNaN;   ///< s: DEM wall time of the whole run (homogenize time for cg_width points)
  double steps = kNaN;  ///< DEM steps of the whole run
  double inertial = kNaN;  ///< measured plate inertial number (params)
  Measure mu, omega, t_b;
  std::map<std::string, Measure> params;
};

Measure Param(const nlohmann::json& p, const std::string& key) {
  Measure m;
  const auto& ps = p.at("parameters");
  if (!ps.contains(key)) return m;
  const auto& e = ps.at(key);
  if (e.contains("value") && e.at("value").is_number()) m.value = e.at("value").get<double>();
  if (e.contains("standard_error") && e.at("standard_error").is_number()) m.se = e.at("standard_error").get<double>();
  return m;
}

// Mean grain spin omega_z over the steady window of stage k, over the shear rate V/H (simple shear
// turns grains at -gamma_dot/2), with the standard error of 4 batch means.
Measure SpinRatio(const fs::path& dir, int k, double begin, double end, double velocity) {
  const dem::TimeseriesTable ts = dem::ReadTimeseries((dir / "timeseries.csv").string());
  const auto& stage = ts.Column("stage");
  const auto& strain = ts.Column("strain");
  const auto& omega = ts.Column("omega_z_mean");
  const auto& height = ts.Column("height");
  std::vector<double> x;
  for (std::size_t i = 0; i < stage.size(); ++i) {
    if (static_cast<int>(std::lround(stage[i])) != k) continue;
    if (strain[i] < begin - 1e-12 || strain[i] > end + 1e-12) continue;
    x.push_back(omega[i] / (velocity / height[i]));
  }
  Measure m;
  if (x.size() < 4) return m;
  double sum = 0;
  for (double v : x) sum += v;
  m.value = sum / static_cast<double>(x.size());
  const std::size_t nb = 4, len = x.size() / nb;
  double var = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    double s = 0;
    for (std::size_t i = b * len; i < (b + 1) * len; ++i) s += x[i];
    var += std::pow(s / static_cast<double>(len) - m.value, 2);
  }
  m.se = std::sqrt(var / (nb - 1) / nb);
  return m;
}

// DEM wall time and steps of a finished run, from the header of its last stage's restart file
// (correct for a run resumed after an interruption: the header carries the time before it).
void RunCost(const fs::path& dir, const dem::Scene& scene, PointResult* r) {
  const fs::path restart = dir / "restart" / ("stage_" + std::to_string(scene.stages.size() - 1) + ".restart");
  if (!fs::exists(restart)) return;
  std::int64_t step = 0;
  dem::RunProgress p;
  dem::ReadRestartHeader(restart.string(), step, p);
  double wall = 0.0;
  std::int64_t steps = 0;
  for (const auto& f : p.finished) {
    wall += f.wall_seconds;
    steps += f.steps;
  }
  r->wall = wall > 0 ? wall : p.wall_seconds;
  r->steps = static_cast<double>(steps > 0 ? steps : step);
}

PointResult ReadPoint(const fs::path& dir, const dem::Scene& scene, int k) {
  PointResult r;
  const fs::path params_path = dir / ("params_stage_" + std::to_string(k) + ".json");
  const fs::path checks_path = dir / "homogenize_checks.json";
  if (!fs::exists(params_path) || !fs::exists(checks_path)) {
    r.status = "no homogenized parameters";
    return r;
  }
  nlohmann::json params, checks;
  std::ifstream(params_path) >> params;
  std::ifstream(checks_path) >> checks;
  r.mu = Param(params, "mu_ss");
  r.t_b = Param(params, "t_b");
  r.inertial = Param(params, "inertial_number").value;
  for (const auto& key : kParams) r.params[key] = Param(params, key);
  for (const auto& s : checks.at("stages")) {
    if (s.at("stage").get<int>() != k) continue;
    const auto& w = s.at("steady");
    if (!w.at("found").get<bool>()) r.status = "no steady state";
    else if (!s.at("failures").empty()) r.status = "check failed";
    if (w.at("strain_begin").is_number() && w.at("strain_end").is_number()) {
      r.omega = SpinRatio(dir, k, w.at("strain_begin").get<double>(), w.at("strain_end").get<double>(),
                          scene.stages[static_cast<std::size_t>(k)].velocity);
    }
  }
  return r;
}

std::string Cell(double x) {
  if (!std::isfinite(x)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// A CSV field, quoted when it holds a comma or a quote.
std::string Field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

double Rel(double x, double ref) { return std::isfinite(x) && std::isfinite(ref) && ref != 0 ? (x - ref) / std::fabs(ref) : kNaN; }

}  // namespace

void AddBenchAccuracyCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "accuracy", "accuracy against wall time, one axis at a time from a reference (time step, density scaling, "
                  "grains, shear speed, coarse-graining width, rolling-dashpot scheme)");
  static std::string scene_path, out_dir, axes_text = "dt,density,grains,speed,cg_width,dashpot";
  static std::vector<std::string> values_text, reference_text;
  static int points = 4, stage = -1, threads = 1;
  static double tolerance = 0.01;
  cmd->add_option("scene", scene_path, "scene file (TOML): the reference, unless --reference changes it")->required();
  cmd->add_option("--out", out_dir, "sweep folder (accuracy.csv, plots, points/ID run folders; reused: "
                                    "finished points are not run again)")->required();
  cmd->add_option("--axes", axes_text, "comma list of: dt, density, grains, speed, cg_width, dashpot");
  cmd->add_option("--points", points, "points per axis including the reference (default values, see --values)")
      ->check(CLI::Range(2, 20));
  cmd->add_option("--values", values_text,
                  "AXIS=v1,v2,... explicit values of an axis (repeatable): dt in Rayleigh steps, density as the "
                  "inertial number of the analysed stage, grains as a count, speed in m/s of the analysed stage "
                  "(every shear stage scaled alike), cg_width in d50, dashpot explicit,stable,implicit (default explicit,stable)");
  cmd->add_option("--reference", reference_text,
                  "AXIS=value (repeatable): the reference point's value on an axis, instead of the scene's");
  cmd->add_option("--stage", stage, "shear stage analysed (default: the last)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance", tolerance, "tolerance on mu for the recommended settings (default 0.01)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", threads, "OpenMP threads per run (default 1; ranks of mpirun run points in parallel)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([] {
    const auto t_start = Clock::now();
    // 1. axes, values and the reference
    std::vector<std::string> axes;
    {
      std::stringstream in(axes_text);
      for (std::string a; std::getline(in, a, ',');) {
        if (a.empty()) continue;
        if (std::find(kAxes.begin(), kAxes.end(), a) == kAxes.end()) {
          throw InputError("command line", "--axes", a, "dt, density, grains, speed, cg_width, dashpot");
        }
        if (std::find(axes.begin(), axes.end(), a) == axes.end()) axes.push_back(a);
      }
      if (axes.empty()) throw InputError("command line", "--axes", axes_text, "at least one axis");
    }
    auto split = [](const std::string& s, const char* opt) {
      const auto eq = s.find('=');
      if (eq == std::string::npos || std::find(kAxes.begin(), kAxes.end(), s.substr(0, eq)) == kAxes.end()) {
        throw InputError("command line", opt, s, "AXIS=VALUES with AXIS one of dt, density, grains, speed, cg_width, dashpot");
      }
      return std::make_pair(s.substr(0, eq), s.substr(eq + 1));
    };
    std::map<std::string, std::string> given_values, given_reference;
    for (const auto& v : values_text) given_values.insert(split(v, "--values"));
    for (const auto& v : reference_text) given_reference.insert(split(v, "--reference"));

    const std::string base_text = ReadText(scene_path);
    const dem::Scene base = dem::ParseSceneText(base_text, scene_path);
    if (stage < 0) {
      for (std::size_t k = 0; k < base.stages.size(); ++k) {
        if (base.stages[k].type == dem::StageSpec::Type::kShear) stage = static_cast<int>(k);
      }
    }
    if (stage < 0 || stage >= static_cast<int>(base.stages.size()) ||
        base.stages[static_cast<std::size_t>(stage)].type != dem::StageSpec::Type::kShear) {
      throw InputError("command line", "--stage", std::to_string(stage), "the index of a shear stage of " + scene_path);
    }
    if (!base.output_hdf5 || base.snapshot_strain <= 0) {
      throw InputError(scene_path, "output.snapshot_strain", Num(base.snapshot_strain),
                       "HDF5 snapshots in the shear stages (output.hdf5 = true, snapshot_strain > 0): homogenize "
                       "needs them");
    }

    // the reference text: the time step as a Rayleigh fraction (so that a density change keeps it),
    // no VTK output (it does not change the physics, only costs time and disk), then --reference
    Reference ref;
    {
      toml::value root = ParseTomlText(base_text, scene_path);
      toml::table& t = Table(root, "time");
      EraseKey(t, "dt");
      SetKey(t, "dt_rayleigh_fraction", base.dt_rayleigh_fraction);
      toml::table& o = Table(root, "output");
      SetKey(o, "vtk", false);
      EraseKey(o, "vtk_strain");
      ref.text = Format(root);
      ref.scene = dem::ParseSceneText(ref.text, scene_path);
    }
    ref.stage = stage;
    auto fill = [&] {
      ref.dt_fraction = ref.scene.dt_rayleigh_fraction;
      ref.inertial = InertialNumber(ref.scene, stage);
      ref.velocity = ref.scene.stages[static_cast<std::size_t>(stage)].velocity;
      ref.grains = ref.scene.count;
    };
    fill();
    for (const auto& [axis, v] : given_reference) {
      std::string note;
      if (axis == "cg_width") {
        ref.cg_width_d50 = ParseNumbers(axis, v).at(0);
        continue;
      }
      if (axis == "dashpot") {
        if (v != "explicit" && v != "stable" && v != "implicit") {
          throw InputError("command line", "--reference dashpot", v, "explicit, stable or implicit");
        }
        ref.dashpot = v;
      }
      const double x = axis == "dashpot" ? kNaN : ParseNumbers(axis, v).at(0);
      ref.text = ApplyAxis(ref.text, scene_path, ref, axis, x, v, &note, false);
      ref.scene = dem::ParseSceneText(ref.text, scene_path + " with --reference " + axis + "=" + v);
      fill();
    }

    // the points of each axis (the reference is one point of every axis)
    std::vector<Point> pts;
    Point r0;
    r0.axis = "reference";
    r0.id = "reference";
    r0.reference = true;
    r0.scene_text = ref.text;
    pts.push_back(r0);
    std::vector<std::string> skipped;
    for (const auto& axis : axes) {
      const double ref_value = axis == "dt"        ? ref.dt_fraction
                               : axis == "density" ? ref.inertial
                               : axis == "grains"  ? ref.grains
                               : axis == "speed"   ? ref.velocity
                               : axis == "cg_width" ? ref.cg_width_d50
                                                    : kNaN;
      std::vector<std::string> texts;  // dashpot values
      std::vector<double> values;
      if (axis == "dashpot") {
        std::string list = given_values.count(axis) ? given_values[axis] : "explicit,stable";
        std::stringstream in(list);
        for (std::string s; std::getline(in, s, ',');) {
          if (s != "explicit" && s != "stable" && s != "implicit") {
            throw InputError("command line", "--values dashpot", s, "explicit, stable or implicit");
          }
          texts.push_back(s);
        }
      } else if (given_values.count(axis)) {
        values = ParseNumbers(axis, given_values[axis]);
      } else {
        // default: from the reference towards the cheap end, geometric
        const int n = points;
        for (int i = 0; i < n; ++i) {
          const double s = static_cast<double>(i) / (n - 1);
          if (axis == "dt") values.push_back(ref_value < 0.8 ? ref_value * std::pow(0.8 / ref_value, s) : ref_value * std::pow(2.0, i));
          if (axis == "density") values.push_back(ref_value < 1e-2 ? ref_value * std::pow(1e-2 / ref_value, s) : ref_value * std::pow(3.0, i));
          if (axis == "grains") values.push_back(ref_value / std::pow(2.0, i));
          if (axis == "speed") values.push_back(ref_value * std::pow(2.0, i));
          if (axis == "cg_width") values.push_back(ref_value * std::pow(2.0, i));
        }
      }
      if (axis == "dashpot") {
        for (const auto& s : texts) {
          if (s == ref.dashpot) {
            Point p = r0;
            p.axis = axis;
            p.value_text = s;
            pts.push_back(p);
            continue;
          }
          Point p;
          p.axis = axis;
          p.value_text = s;
          p.id = PointId(axis, s);
          std::string note;
          p.scene_text = ApplyAxis(ref.text, scene_path, ref, axis, kNaN, s, &note);
          try {
            dem::ParseSceneText(p.scene_text, scene_path + " (" + p.id + ")");
          } catch (const InputError& e) {
            // a build whose scene schema lacks time.rolling_dashpot skips the axis
            skipped.push_back("dashpot=" + s + ": not available in this build (" + e.what() +
                              "); the axis needs the scene key time.rolling_dashpot");
            continue;
          }
          pts.push_back(p);
        }
        continue;
      }
      bool has_ref = false;
      for (double v : values) has_ref = has_ref || std::fabs(v - ref_value) <= 1e-9 * std::fabs(ref_value);
      if (!has_ref) values.insert(values.begin(), ref_value);
      for (double v : values) {
        Point p;
        p.axis = axis;
        p.value = v;
        p.value_text = Num(v);
        // the cg_width axis's reference is the reference run homogenized again at the reference width,
        // so that every point of that axis is timed and computed alike
        if (std::fabs(v - ref_value) <= 1e-9 * std::fabs(ref_value) && axis != "cg_width") {
          p.reference = true;
          p.id = "reference";
          p.value = ref_value;
          p.value_text = Num(ref_value);
          if (axis == "grains") p.value_text = std::to_string(ref.grains);
          pts.push_back(p);
          continue;
        }
        p.id = PointId(axis, p.value_text);
        if (axis == "cg_width") {
          p.reference = std::fabs(v - ref_value) <= 1e-9 * std::fabs(ref_value);
          p.homogenize_only = true;
          p.cg_width = v * ref.scene.d50();
        } else {
          p.scene_text = ApplyAxis(ref.text, scene_path, ref, axis, v, "", &p.note);
          const dem::Scene s = dem::ParseSceneText(p.scene_text, scene_path + " (" + p.id + ")");
          if (axis == "dt") {
            const dem::StepBounds b = dem::ComputeStepBounds(s);
            if (b.rolling_dashpot_limit > 0) {
              const double limit = b.rolling_dashpot_limit / b.rayleigh;
              // the stable scheme has no dashpot limit: the explicit one is named for comparison only,
              // and a point beyond it is not flagged (accuracy.py excludes flagged points)
              p.note += std::string(p.note.empty() ? "" : "; ") +
                        (b.rolling_dashpot_stable ? "stable dashpot (the explicit scheme's limit: " + Num(limit) + " Rayleigh steps)"
                                                  : "explicit rolling-dashpot limit " + Num(limit) + " Rayleigh steps" +
                                                        (v > limit ? " (above it: spin-jitter expected)" : ""));
            }
          }
          if (axis == "grains") {
            p.value = s.count;
            p.value_text = std::to_string(s.count);
            p.id = PointId(axis, p.value_text);
          }
        }
        pts.push_back(p);
      }
    }

    // 2. the runs (through the point runner: resumable, MPI ranks)
    const fs::path out(out_dir);
    fs::create_directories(out / "points");
    std::vector<PointJob> jobs;
    std::map<std::string, bool> seen;
    for (const Point& p : pts) {
      if (p.homogenize_only || seen[p.id]) continue;
      seen[p.id] = true;
      PointJob j;
      j.id = p.id;
      j.dir = (out / "points" / p.id).string();
      j.scene_text = p.scene_text;
      j.source = scene_path + " (" + p.id + ")";
      jobs.push_back(j);
    }
    const bool root = IsRootRank();
    if (root) {
      std::printf("gouge bench accuracy: %zu runs (%zu axes, analysed stage %d, reference %s) into %s\n", jobs.size(),
                  axes.size(), stage, (out / "points" / "reference").c_str(), out_dir.c_str());
      for (const auto& s : skipped) std::printf("  skipped: %s\n", s.c_str());
      std::fflush(stdout);
    }
    const std::vector<PointOutcome> outcomes = RunPoints(jobs, threads, "bench accuracy " + out_dir);
    if (!root) return;
    std::map<std::string, const PointOutcome*> outcome_of;
    for (const auto& o : outcomes) outcome_of[o.id] = &o;

    // 3. coarse-graining widths: homogenize the reference run again into its own folder
    const fs::path ref_dir = out / "points" / "reference";
    const std::string self = SelfPath();
    std::map<std::string, double> cg_seconds;
    for (const Point& p : pts) {
      if (!p.homogenize_only) continue;
      const fs::path dir = out / "points" / p.id;
      const fs::path done = dir / "accuracy_cg_done.json";
      if (fs::exists(done)) {
        nlohmann::json j;
        std::ifstream(done) >> j;
        if (j.value("width_m", 0.0) == p.cg_width) {
          cg_seconds[p.id] = j.value("wall_seconds", kNaN);
          continue;
        }
      }
      const auto* ro = outcome_of["reference"];
      if (ro == nullptr || !ro->ok) continue;
      fs::create_directories(dir);
      // the reference run's inputs, linked (homogenize writes its outputs beside them, not into run.h5)
      for (const char* name : {"scene.toml", "timeseries.csv", "snapshots"}) {
        std::error_code ec;
        fs::remove_all(dir / name, ec);
        fs::create_symlink(fs::absolute(ref_dir / name), dir / name);
      }
      std::printf("gouge bench accuracy: homogenize the reference with width %s d50 (%s)\n", p.value_text.c_str(),
                  p.id.c_str());
      std::fflush(stdout);
      const auto t0 = Clock::now();
      char width[64];
      std::snprintf(width, sizeof width, "%.17g", p.cg_width);
      const std::string command = Quote(self) + " homogenize " + Quote(dir.string()) + " --quiet --width " + width +
                                  " > " + Quote((dir / "homogenize.log").string()) + " 2>&1";
      const int status = std::system(command.c_str());
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
      if (code == 0 || code == 1) {
        cg_seconds[p.id] = secs;
        WriteAtomically(done, nlohmann::json{{"width_m", p.cg_width}, {"wall_seconds", secs}, {"exit", code}}.dump(2));
      } else {
        std::printf("  homogenize failed (exit %d): %s\n", code, (dir / "homogenize.log").c_str());
      }
    }

    // 4. measures and errors
    std::vector<PointResult> res;
    for (const Point& p : pts) {
      const fs::path dir = out / "points" / p.id;
      PointResult r;
      if (p.homogenize_only) {
        if (!cg_seconds.count(p.id)) {
          r.status = "homogenize failed";
        } else {
          r = ReadPoint(dir, ref.scene, stage);
          r.wall = cg_seconds[p.id];
        }
      } else {
        const auto* o = outcome_of[p.id];
        if (o == nullptr || !o->ok) {
          r.status = "failed: " + (o ? o->message : std::string("not run"));
        } else {
          const dem::Scene s = dem::ParseSceneFile((dir / "scene.toml").string());
          r = ReadPoint(dir, s, stage);
          RunCost(dir, s, &r);
        }
      }
      res.push_back(r);
    }
    // each axis's reference numbers (the cg_width axis: the reference run homogenized at the reference width)
    std::map<std::string, const PointResult*> ref_of;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (pts[i].reference) ref_of[pts[i].axis] = &res[i];
    }
    std::ostringstream csv;
    csv << "axis,value,unit,reference,id,status,wall_s,steps,inertial_number,mu,mu_se,dmu,dmu_se,mu_verdict,"
           "omega_ratio,omega_ratio_se,domega_rel,t_b,t_b_se,dt_b_rel";
    for (const auto& k : kParams) csv << "," << k << "," << k << "_se,d" << k << "_rel";
    csv << ",note\n";
    std::string table;
    char line[512];
    std::snprintf(line, sizeof line, "%-9s %-10s %9s %-18s %-26s %8s %8s %9s  %s\n", "axis", "value", "wall s",
                  "mu_ss +- SE", "mu - mu_ref (+- SE)", "spin %", "t_b %", "params %", "status");
    table += line;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Point& p = pts[i];
      if (p.axis == "reference") continue;  // listed once per axis
      const PointResult& r = res[i];
      const PointResult* rr = ref_of.count(p.axis) ? ref_of[p.axis] : nullptr;
      const bool same = p.reference;
      const double dmu = rr ? r.mu.value - rr->mu.value : kNaN;
      // homogenize-only points share the reference's run: its plate friction, not an independent sample
      const double dmu_se = !rr ? kNaN : p.homogenize_only ? 0.0 : std::hypot(r.mu.se, rr->mu.se);
      // a point (or reference) that reached no steady state quotes no error: no verdict on noise
      std::string verdict = !std::isfinite(dmu) ? "n/a"
                            : same              ? "reference"
                            : p.homogenize_only ? "same run"
                            : !std::isfinite(dmu_se) ? "not steady"
                            : std::fabs(dmu) < dmu_se ? "within noise"
                                                      : "significant";
      const double dom = rr ? Rel(r.omega.value, rr->omega.value) : kNaN;
      const double dtb = rr ? Rel(r.t_b.value, rr->t_b.value) : kNaN;
      double worst = same ? 0.0 : kNaN;
      std::string worst_key;
      csv << p.axis << "," << (std::isfinite(p.value) ? Cell(p.value) : p.value_text) << "," << AxisUnit(p.axis) << ","
          << (same ? 1 : 0) << "," << p.id << "," << Field(r.status) << "," << Cell(r.wall) << "," << Cell(r.steps) << ","
          << Cell(r.inertial) << "," << Cell(r.mu.value) << "," << Cell(r.mu.se) << "," << Cell(same ? 0.0 : dmu) << ","
          << Cell(dmu_se) << "," << verdict << "," << Cell(r.omega.value) << "," << Cell(r.omega.se) << ","
          << Cell(same ? 0.0 : dom) << "," << Cell(r.t_b.value) << "," << Cell(r.t_b.se) << "," << Cell(same ? 0.0 : dtb);
      for (const auto& k : kParams) {
        const Measure& m = r.params.count(k) ? r.params.at(k) : Measure{};
        const double d = same ? 0.0 : rr && rr->params.count(k) ? Rel(m.value, rr->params.at(k).value) : kNaN;
        if (!same && std::isfinite(d) && (!std::isfinite(worst) || std::fabs(d) > std::fabs(worst))) {
          worst = d;
          worst_key = k;
        }
        csv << "," << Cell(m.value) << "," << Cell(m.se) << "," << Cell(d);
      }
      csv << "," << Field(p.note) << "\n";
      char dmu_text[64], mu_text[64];
      if (std::isfinite(r.mu.se)) {
        std::snprintf(mu_text, sizeof mu_text, "%.4f +- %.4f", r.mu.value, r.mu.se);
      } else {
        std::snprintf(mu_text, sizeof mu_text, "%.4f not steady", r.mu.value);
      }
      std::snprintf(dmu_text, sizeof dmu_text, "%+.4f (+- %.4f) %s", same ? 0.0 : dmu, dmu_se,
                    verdict == "within noise" ? "noise" : verdict == "significant" ? "SIGNIF" : "");
      std::snprintf(line, sizeof line, "%-9s %-10s %9.1f %-18s %-26s %+8.1f %+8.1f %+9.1f  %s%s\n", p.axis.c_str(),
                    p.value_text.c_str(), r.wall, mu_text, dmu_text, 100 * (same ? 0.0 : dom), 100 * (same ? 0.0 : dtb),
                    100 * worst, (worst_key.empty() ? "" : "(" + worst_key + ") ").c_str(), r.status.c_str());
      table += line;
    }
    WriteAtomically(out / "accuracy.csv", csv.str());
    std::string text = "== gouge bench accuracy: " + base.name + " (" + scene_path + "), stage " + std::to_string(stage) +
                       "; reference: dt " + Num(ref.dt_fraction) + " Rayleigh, I " + Num(ref.inertial) + ", " +
                       std::to_string(ref.grains) + " grains, V " + Num(ref.velocity) + " m/s, cg width " +
                       Num(ref.cg_width_d50) + " d50, dashpot " + ref.dashpot + "\n" + table +
                       "spin: mean omega_z / (V/H) in the steady window; params %: the largest relative change among " +
                       "G, Gc, M_roll, zeta_r, mu_rho, chi_r; noise: |mu - mu_ref| < combined SE\n";
    for (const auto& s : skipped) text += "skipped: " + s + "\n";
    WriteAtomically(out / "summary.txt", text);
    std::printf("%s", text.c_str());
    std::fflush(stdout);

    // 5. plots and the recommendation
    const std::string plot = "/usr/bin/python3 " + Quote(std::string(GOUGE_SCRIPTS_DIR) + "/plots/accuracy.py") + " " +
                             Quote(out_dir) + " --tolerance " + Cell(tolerance);
    const int status = std::system(plot.c_str());
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("the plot script failed: " + plot);
    std::printf("gouge bench accuracy: %s/accuracy.csv, summary.txt, accuracy_pareto.png, accuracy_values.png, "
                "recommended.md; %.0f s\n",
                out_dir.c_str(), std::chrono::duration<double>(Clock::now() - t_start).count());
  });
}

}  // namespace gouge::apps
