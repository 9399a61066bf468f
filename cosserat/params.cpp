#include "cosserat/params.h"
#include "common/json_input.h"
#include "common/toml_input.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <toml.hpp>

#include "cosserat/errors.h"

namespace gouge::cosserat {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Declared params.json keys: unit, range, and whether the lower end is open (docs/reference/params-json.md).
struct KeySpec {
  const char* unit;
  double lo, hi;
  bool lo_open;
  bool required;
};

const std::map<std::string, KeySpec>& Schema() {
  static const std::map<std::string, KeySpec> schema = {
      {"mu_peak", {"-", 0, 2, true, true}},     {"mu_ss", {"-", 0, 2, true, true}},
      {"softening", {"-", 0, 100, true, false}}, {"beta_peak", {"-", 0, 1, false, false}},
      {"beta_decay", {"-", 0, 100, true, false}}, {"G", {"Pa", 0, 1e12, true, true}},
      {"K", {"Pa", 0, 1e12, true, true}},        {"Gc", {"Pa", 0, 1e12, false, false}},
      {"M_roll", {"N", 0, 1e9, true, false}},    {"R", {"m", 0, 1, false, true}},
      {"d50", {"m", 0, 1, true, true}},          {"h1", {"-", -10, 10, false, false}},
      {"h2", {"-", -10, 10, false, false}},      {"h3", {"-", -10, 10, false, false}},
      {"h4", {"-", -10, 10, false, false}},      {"eta_omega", {"-", 0, 2, false, false}},
      {"K0", {"-", 0, 3, true, false}},          {"P", {"Pa", 0, 1e10, true, false}},
      {"H0", {"m", 0, 10, true, false}},
  };
  return schema;
}

// Keys of the schema that the layer does not use (accepted silently).
const std::set<std::string>& Informational() {
  static const std::set<std::string> keys = {
      "r_mean", "inertial_number", "gamma_peak", "mu_dp", "G_voigt", "Gc_voigt", "M_std", "zeta_r",
      "mu_rho", "chi_r", "chi_r_plastic", "chi_v", "g1", "g2", "g3", "g4", "t_b", "y_c", "couple_ratio",
      "t_b_over_d50", "K0_x", "K0_z", "eta_omega_bottom", "eta_omega_top", "inertial_number_band",
      "mu_roll_dem"};
  return keys;
}

std::string RangeText(const KeySpec& k) {
  std::string s = k.lo_open ? "(" : "[";
  s += FormatValue(k.lo) + ", " + (k.hi == kInf ? std::string("inf") : FormatValue(k.hi)) + "]";
  return std::string("a finite number in ") + s + " " + k.unit;
}

}  // namespace

ParamsFile LoadParams(const std::string& path, std::vector<std::string>* warnings) {
  ParamsFile out;
  out.source = path;
  const nlohmann::json j = ParseJsonFile(path, "a readable parameter file (JSON)");
  if (!j.is_object()) ThrowInput(path, "", "", "the top level must be an object of parameter entries");
  // The params.json that `gouge homogenize` writes keeps the entries under "parameters" (beside
  // "schema" and "source") with "standard_error"; a hand-written file may give them at the top level.
  const nlohmann::json& root = j.contains("parameters") && j["parameters"].is_object() ? j["parameters"] : j;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& key = it.key();
    auto spec = Schema().find(key);
    if (spec == Schema().end()) {
      if (!Informational().count(key) && key.rfind("_", 0) != 0 && key != "meta" && warnings)
        warnings->push_back(path + ": unknown key '" + key + "' ignored");
      continue;
    }
    const nlohmann::json& e = it.value();
    if (e.is_object() && e.contains("value") && e["value"].is_null()) continue;  // not measured: as absent
    ParamEntry entry;
    const nlohmann::json* v = &e;
    if (e.is_object()) {
      if (!e.contains("value")) ThrowInput(path, key + ".value", "(missing)", RangeText(spec->second));
      v = &e["value"];
      if (e.contains("stderr") && e["stderr"].is_number()) entry.stderr_ = e["stderr"].get<double>();
      if (e.contains("standard_error") && e["standard_error"].is_number())
        entry.stderr_ = e["standard_error"].get<double>();
      if (e.contains("unit")) {
        if (!e["unit"].is_string()) ThrowInput(path, key + ".unit", e["unit"].dump(), "a string");
        entry.unit = e["unit"].get<std::string>();
        const std::string want = spec->second.unit;
        const bool dimensionless = want == "-" && (entry.unit.empty() || entry.unit == "-" || entry.unit == "1");
        if (!dimensionless && entry.unit != want) ThrowInput(path, key + ".unit", entry.unit, "unit " + want);
      }
    }
    if (!v->is_number()) ThrowInput(path, key, v->dump(), RangeText(spec->second));
    entry.value = v->get<double>();
    const KeySpec& k = spec->second;
    const bool below = k.lo_open ? !(entry.value > k.lo) : !(entry.value >= k.lo);
    if (!std::isfinite(entry.value) || below || entry.value > k.hi)
      ThrowInput(path, key, FormatValue(entry.value), RangeText(k));
    out.entries[key] = entry;
  }
  // homogenize measures K0 and eta_omega per direction / per plate: the layer takes their means
  auto mean_of = [&](const char* a, const char* b) {
    ParamEntry e;
    e.value = 0.5 * (root.at(a).at("value").get<double>() + root.at(b).at("value").get<double>());
    return e;  // dimensionless
  };
  auto has_number = [&](const char* k) {
    return root.contains(k) && root.at(k).is_object() && root.at(k).contains("value") && root.at(k).at("value").is_number();
  };
  if (!out.Has("K0") && has_number("K0_x") && has_number("K0_z")) out.entries["K0"] = mean_of("K0_x", "K0_z");
  if (!out.Has("eta_omega") && has_number("eta_omega_bottom") && has_number("eta_omega_top"))
    out.entries["eta_omega"] = mean_of("eta_omega_bottom", "eta_omega_top");
  for (const auto& [key, spec] : Schema())
    if (spec.required && !out.Has(key)) ThrowInput(path, key, "(missing)", "required: " + RangeText(spec));
  if (out.Get("mu_ss") > out.Get("mu_peak"))
    ThrowInput(path, "mu_ss", FormatValue(out.Get("mu_ss")), "at most mu_peak = " + FormatValue(out.Get("mu_peak")));
  if (out.Get("mu_ss") < out.Get("mu_peak") && !out.Has("softening"))
    ThrowInput(path, "softening", "(missing)", "required when mu_ss < mu_peak: strain scale in (0, 100]");
  if (out.Get("beta_peak", 0.0) >= out.Get("mu_ss"))
    ThrowInput(path, "beta_peak", FormatValue(out.Get("beta_peak")),
               "below mu_ss = " + FormatValue(out.Get("mu_ss")) + " (non-negative dissipation)");
  const double h1 = out.Get("h1", 2.0 / 3.0), h2 = out.Get("h2", -1.0 / 6.0);
  const double h3 = out.Get("h3", 2.0 / 3.0), h4 = out.Get("h4", -1.0 / 6.0);
  if (!(h1 + h2 > 0) || !(h1 - h2 > 0)) ThrowInput(path, "h1/h2", FormatValue(h1) + "/" + FormatValue(h2), "h1 + h2 > 0 and h1 - h2 > 0");
  if (!(h3 + h4 > 0) || !(h3 - h4 > 0)) ThrowInput(path, "h3/h4", FormatValue(h3) + "/" + FormatValue(h4), "h3 + h4 > 0 and h3 - h4 > 0");
  return out;
}

SolverSettings LoadSolverSettings(const std::string& path) {
  SolverSettings s;
  s.source = path;
  const toml::value root = ParseTomlFile(path);
  const std::map<std::string, std::set<std::string>> allowed = {
      {"mesh", {"cells"}},
      {"loading", {"strain_max", "velocity", "dgamma", "dgamma_min", "dgamma_max", "profiles_at", "stage"}},
      {"material", {"friction_law", "mu_hardening", "mu_floor", "dilatancy_law", "cohesion", "bending", "classical",
                    "normal_stress", "height"}},
      {"boundary", {"rotation"}},
      {"imperfection", {"amplitude", "position", "width"}},
      {"solver", {"rtol", "atol", "max_iterations", "max_steps"}},
      {"output", {"hdf5", "vtk"}},
  };
  if (!root.is_table()) ThrowInput(path, "", "", "the top level must be a table");
  for (const auto& [section, table] : root.as_table()) {
    auto a = allowed.find(section);
    if (a == allowed.end()) ThrowInput(path, section, "", "unknown section; allowed: mesh, loading, material, boundary, imperfection, solver, output");
    if (!table.is_table()) ThrowInput(path, section, "", "must be a table");
    for (const auto& [key, value] : table.as_table())
      if (!a->second.count(key)) ThrowInput(path, section + "." + key, toml::format(value), "unknown key");
  }
  auto num = [&](const char* sec, const char* key, double* dst) {
    if (!root.contains(sec) || !root.at(sec).contains(key)) return;
    const toml::value& v = root.at(sec).at(key);
    if (v.is_floating()) *dst = v.as_floating();
    else if (v.is_integer()) *dst = static_cast<double>(v.as_integer());
    else ThrowInput(path, std::string(sec) + "." + key, toml::format(v), "a number");
  };
  auto integer = [&](const char* sec, const char* key, auto* dst) {
    if (!root.contains(sec) || !root.at(sec).contains(key)) return;
    const toml::value& v = root.at(sec).at(key);
    if (!v.is_integer()) ThrowInput(path, std::string(sec) + "." + key, toml::format(v), "an integer");
    *dst = static_cast<std::remove_pointer_t<decltype(dst)>>(v.as_integer());
  };
  auto str = [&](const char* sec, const char* key, std::string* dst) {
    if (!root.contains(sec) || !root.at(sec).contains(key)) return;
    const toml::value& v = root.at(sec).at(key);
    if (!v.is_string()) ThrowInput(path, std::string(sec) + "." + key, toml::format(v), "a string");
    *dst = v.as_string().str;
  };
  auto boolean = [&](const char* sec, const char* key, bool* dst) {
    if (!root.contains(sec) || !root.at(sec).contains(key)) return;
    const toml::value& v = root.at(sec).at(key);
    if (!v.is_boolean()) ThrowInput(path, std::string(sec) + "." + key, toml::format(v), "true or false");
    *dst = v.as_boolean();
  };
  integer("mesh", "cells", &s.cells);
  num("loading", "strain_max", &s.strain_max);
  num("loading", "velocity", &s.velocity);
  num("loading", "dgamma", &s.control.dgamma);
  num("loading", "dgamma_min", &s.control.dgamma_min);
  s.control.dgamma_max = s.control.dgamma;
  num("loading", "dgamma_max", &s.control.dgamma_max);
  if (root.contains("loading") && root.at("loading").contains("profiles_at")) {
    const toml::value& v = root.at("loading").at("profiles_at");
    if (!v.is_array()) ThrowInput(path, "loading.profiles_at", toml::format(v), "an array of strains");
    s.profiles_at.clear();
    for (const auto& x : v.as_array()) {
      if (!x.is_floating() && !x.is_integer()) ThrowInput(path, "loading.profiles_at", toml::format(v), "an array of numbers");
      s.profiles_at.push_back(x.is_floating() ? x.as_floating() : static_cast<double>(x.as_integer()));
    }
  }
  if (root.contains("loading") && root.at("loading").contains("stage")) {
    const toml::value& v = root.at("loading").at("stage");
    if (!v.is_array()) ThrowInput(path, "loading.stage", toml::format(v), "an array of tables [[loading.stage]]");
    for (const auto& st : v.as_array()) {
      if (!st.is_table() || !st.contains("strain"))
        ThrowInput(path, "loading.stage", toml::format(st), "tables with strain (and velocity)");
      Stage stage{0, s.velocity};
      const toml::value& g = st.at("strain");
      stage.strain = g.is_floating() ? g.as_floating() : static_cast<double>(g.as_integer());
      if (st.contains("velocity")) {
        const toml::value& w = st.at("velocity");
        stage.velocity = w.is_floating() ? w.as_floating() : static_cast<double>(w.as_integer());
      }
      s.stages.push_back(stage);
    }
  }
  str("material", "friction_law", &s.friction_law);
  num("material", "mu_hardening", &s.mu_hardening);
  num("material", "mu_floor", &s.mu_floor);
  str("material", "dilatancy_law", &s.dilatancy_law);
  num("material", "cohesion", &s.cohesion);
  str("material", "bending", &s.bending);
  boolean("material", "classical", &s.classical);
  num("material", "normal_stress", &s.normal_stress);
  num("material", "height", &s.height);
  str("boundary", "rotation", &s.rotation);
  num("imperfection", "amplitude", &s.imperfection);
  num("imperfection", "position", &s.imperfection_y0);
  num("imperfection", "width", &s.imperfection_width);
  num("solver", "rtol", &s.rtol);
  num("solver", "atol", &s.atol);
  integer("solver", "max_iterations", &s.max_iterations);
  integer("solver", "max_steps", &s.control.max_steps);
  boolean("output", "hdf5", &s.write_hdf5);
  boolean("output", "vtk", &s.write_vtk);
  ValidateSettings(s);
  return s;
}

void ValidateSettings(const SolverSettings& s) {
  const std::string& src = s.source;
  auto range = [&](const char* key, double v, double lo, double hi, bool lo_open) {
    const bool below = lo_open ? !(v > lo) : !(v >= lo);
    if (!std::isfinite(v) || below || v > hi)
      ThrowInput(src, key, FormatValue(v),
                 std::string(lo_open ? "(" : "[") + FormatValue(lo) + ", " + FormatValue(hi) + "]");
  };
  if (s.cells != 0 && (s.cells < 4 || s.cells > 1000000)) ThrowInput(src, "mesh.cells", std::to_string(s.cells), "[4, 1000000] (0: R/4)");
  range("loading.strain_max", s.strain_max, 0, 100, true);
  range("loading.velocity", s.velocity, 0, 1e3, true);
  range("loading.dgamma", s.control.dgamma, 0, 0.1, true);
  range("loading.dgamma_min", s.control.dgamma_min, 0, s.control.dgamma, true);
  range("loading.dgamma_max", s.control.dgamma_max, s.control.dgamma, 1.0, false);
  for (double p : s.profiles_at) range("loading.profiles_at", p, 0, 100, false);
  for (const Stage& st : s.stages) {
    range("loading.stage.strain", st.strain, -100, 100, false);
    range("loading.stage.velocity", st.velocity, 0, 1e3, true);
  }
  if (s.friction_law != "exponential" && s.friction_law != "linear") ThrowInput(src, "material.friction_law", s.friction_law, "exponential or linear");
  if (s.dilatancy_law != "exponential" && s.dilatancy_law != "constant") ThrowInput(src, "material.dilatancy_law", s.dilatancy_law, "exponential or constant");
  if (s.bending != "conventional" && s.bending != "roll") ThrowInput(src, "material.bending", s.bending, "conventional (M = 4 G R^2) or roll (M = M_roll)");
  range("material.mu_hardening", s.mu_hardening, -100, 100, false);
  range("material.mu_floor", s.mu_floor, 0, 2, false);
  range("material.cohesion", s.cohesion, 0, 1e9, false);
  if (s.normal_stress != 0) range("material.normal_stress", s.normal_stress, 0, 1e10, true);
  if (s.height != 0) range("material.height", s.height, 0, 10, true);
  static const std::set<std::string> rot = {"auto", "locked", "follow", "free", "ratio"};
  if (!rot.count(s.rotation)) ThrowInput(src, "boundary.rotation", s.rotation, "auto, locked, follow, free or ratio");
  range("imperfection.amplitude", s.imperfection, 0, 0.5, false);
  range("imperfection.position", s.imperfection_y0, 0, 1, false);
  range("imperfection.width", s.imperfection_width, 0, 10, false);
  range("solver.rtol", s.rtol, 0, 1e-2, true);
  range("solver.atol", s.atol, 0, 1e9, false);
  if (s.max_iterations < 1 || s.max_iterations > 1000) ThrowInput(src, "solver.max_iterations", std::to_string(s.max_iterations), "[1, 1000]");
}

LayerSetup MakeSetup(const ParamsFile& p, const SolverSettings& s, std::vector<Stage>* stages) {
  LayerSetup out;
  Material& m = out.material;
  m.K = p.Get("K");
  m.G = p.Get("G");
  m.Gc = p.Get("Gc", 0.5 * m.G);  // fallback G/2 (docs/theory/homogenization.md#parameter-export)
  m.R = s.classical ? 0.0 : p.Get("R");
  m.h1 = p.Get("h1", m.h1);
  m.h2 = p.Get("h2", m.h2);
  m.h3 = p.Get("h3", m.h3);
  m.h4 = p.Get("h4", m.h4);
  if (m.Classical()) {
    m.Gc = 0;
    m.M0 = 0;
    m.h3 = m.h4 = 0;
  } else {
    if (!(m.Gc > 0)) ThrowInput(p.source, "Gc", FormatValue(m.Gc), "> 0 Pa when R > 0 (or run with classical = true)");
    if (s.bending == "roll") {
      if (!p.Has("M_roll")) ThrowInput(p.source, "M_roll", "(missing)", "required with bending = \"roll\"");
      m.M0 = 2.0 * p.Get("M_roll") / (m.L2 + m.L3);  // so that M = M0 (L2 + L3)/2 = M_roll
    } else {
      m.M0 = m.G * m.R * m.R;  // M = 4 G R^2 (docs/theory/cosserat.md#elasticity)
    }
  }
  m.friction_law = s.friction_law == "linear" ? FrictionLaw::kLinear : FrictionLaw::kExponential;
  m.mu_peak = p.Get("mu_peak");
  m.mu_ss = p.Get("mu_ss");
  m.gamma_s = p.Get("softening", 1.0);
  m.mu0 = m.mu_peak;
  m.h_mu = s.mu_hardening;
  m.mu_floor = s.mu_floor;
  m.dilatancy_law = s.dilatancy_law == "constant" ? DilatancyLaw::kConstant : DilatancyLaw::kExponential;
  m.beta_peak = p.Get("beta_peak", 0.0);
  m.gamma_beta = p.Get("beta_decay", 1.0);
  m.cohesion = s.cohesion;
  out.height = s.height > 0 ? s.height : p.Get("H0", 0.0);
  if (!(out.height > 0)) ThrowInput(p.source, "H0", "(missing)", "layer height in (0, 10] m, in params.json or [material] height");
  out.normal_stress = s.normal_stress > 0 ? s.normal_stress : p.Get("P", 0.0);
  if (!(out.normal_stress > 0)) ThrowInput(p.source, "P", "(missing)", "normal stress in (0, 1e10] Pa, in params.json or [material] normal_stress");
  out.K0 = p.Get("K0", 1.0);
  const double h_default = m.Classical() ? p.Get("d50") / 4 : m.R / 4;  // default h = R/4 (docs/theory/cosserat.md#discretisation-and-solution)
  // elements of R/4 must fit the mesh limit, else the length is below what the layer can resolve
  if (!(out.height / h_default <= 1e6)) {
    ThrowInput(p.source, m.Classical() ? "d50" : "R", FormatValue(4 * h_default),
               "at least H0 / 250000 = " + FormatValue(out.height / 2.5e5) + " m (elements of R/4 over H0, at most 1e6)");
  }
  out.cells = s.cells > 0 ? s.cells : std::max(40, static_cast<int>(std::ceil(out.height / h_default)));
  // Rotation condition from eta_omega (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection).
  const double eta = p.Get("eta_omega", 0.0);
  RotationBc bc = RotationBc::kLocked;
  double ratio = 0;
  if (s.rotation == "auto") {
    if (eta < 0.3) bc = RotationBc::kLocked;
    else if (eta > 0.7) bc = RotationBc::kFollow;
    else { bc = RotationBc::kRatio; ratio = eta; }
  } else if (s.rotation == "locked") bc = RotationBc::kLocked;
  else if (s.rotation == "follow") bc = RotationBc::kFollow;
  else if (s.rotation == "free") bc = RotationBc::kFree;
  else { bc = RotationBc::kRatio; ratio = eta; }
  out.rotation_bottom = out.rotation_top = bc;
  out.eta_bottom = out.eta_top = ratio;
  out.imperfection = s.imperfection;
  out.imperfection_y0 = s.imperfection_y0 * out.height;
  out.imperfection_width = s.imperfection_width > 0 ? s.imperfection_width
                                                    : (m.Classical() ? 0.5 * out.height / out.cells : 2.0 * m.R);
  if (m.Classical() && s.imperfection_width <= 0) {
    // 2R = 0: weaken the element that contains y0, at its centre, so that one element is the weakest.
    const double h = out.height / out.cells;
    const int e = std::min(out.cells - 1, static_cast<int>(out.imperfection_y0 / h));
    out.imperfection_y0 = (e + 0.5) * h;
  }
  out.rtol = s.rtol;
  out.atol = s.atol;
  out.max_iterations = s.max_iterations;
  if (stages) *stages = s.stages.empty() ? std::vector<Stage>{Stage{s.strain_max, s.velocity}} : s.stages;
  return out;
}

}  // namespace gouge::cosserat
