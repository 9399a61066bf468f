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

#include "common/json_keys.h"
#include "common/toml_input.h"
#include "common/toml_keys.h"
#include "cosserat/errors.h"

namespace gouge::cosserat {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr bool kOpen = true;
constexpr bool kClosed = false;
using K = KeyKind;

// Row: path, kind, unit, min, max, min open, max open, choices, default, needs (unused here), help.
// params.json entries the layer reads (docs/reference/params-json.md; "" unit: dimensionless, written
// "-", "1" or ""). Defaults that depend on other entries are applied by MakeSetup; the help says which.
constexpr KeyDecl kParamsKeys[] = {
    {"mu_peak", K::kDouble, "", 0, 2, kOpen, kClosed, "", kRequired, "", "peak friction tau/sigma_n"},
    {"mu_ss", K::kDouble, "", 0, 2, kOpen, kClosed, "", kRequired, "", "steady friction, at most mu_peak"},
    {"softening", K::kDouble, "", 0, 100, kOpen, kClosed, "", "", "",
     "strain scale of the friction softening; needed when mu_ss < mu_peak"},
    {"beta_peak", K::kDouble, "", 0, 1, kClosed, kClosed, "", "0", "", "peak dilatancy, below mu_ss"},
    {"beta_decay", K::kDouble, "", 0, 100, kOpen, kClosed, "", "1", "", "strain scale of the dilatancy decay"},
    {"G", K::kDouble, "Pa", 0, 1e12, kOpen, kClosed, "", kRequired, "", "shear modulus"},
    {"K", K::kDouble, "Pa", 0, 1e12, kOpen, kClosed, "", kRequired, "", "bulk modulus"},
    {"Gc", K::kDouble, "Pa", 0, 1e12, kClosed, kClosed, "", "", "", "Cosserat shear modulus; default G / 2"},
    {"M_roll", K::kDouble, "N", 0, 1e9, kOpen, kClosed, "", "", "", "bending modulus for bending = \"roll\""},
    {"R", K::kDouble, "m", 0, 1, kClosed, kClosed, "", kRequired, "", "internal length"},
    {"d50", K::kDouble, "m", 0, 1, kOpen, kClosed, "", kRequired, "", "median grain diameter"},
    {"h1", K::kDouble, "", -10, 10, kClosed, kClosed, "", "", "", "invariant coefficient; default 2/3"},
    {"h2", K::kDouble, "", -10, 10, kClosed, kClosed, "", "", "", "invariant coefficient; default -1/6"},
    {"h3", K::kDouble, "", -10, 10, kClosed, kClosed, "", "", "", "invariant coefficient; default 2/3"},
    {"h4", K::kDouble, "", -10, 10, kClosed, kClosed, "", "", "", "invariant coefficient; default -1/6"},
    {"eta_omega", K::kDouble, "", 0, 2, kClosed, kClosed, "", "0", "",
     "plate spin ratio (default: mean of eta_omega_bottom and eta_omega_top)"},
    {"K0", K::kDouble, "", 0, 3, kOpen, kClosed, "", "1", "", "earth-pressure ratio (default: mean of K0_x and K0_z)"},
    {"P", K::kDouble, "Pa", 0, 1e10, kOpen, kClosed, "", "", "", "normal stress (or [material] normal_stress)"},
    {"H0", K::kDouble, "m", 0, 10, kOpen, kClosed, "", "", "", "layer height (or [material] height)"},
    {"V", K::kDouble, "m/s", 0, 1e3, kOpen, kClosed, "", "", "", "plate speed (or [loading] velocity; default 1e-5 m/s)"},
    {"strain_stage", K::kDouble, "", 0, 100, kOpen, kClosed, "", "", "", "strain to reach (or [loading] strain_max; default 1)"},
    {"rho_s", K::kDouble, "kg/m^3", 0, 1e16, kOpen, kClosed, "", "", "", "grain density (needed by the mu(I) law)"},
    // mu(I) (docs/theory/cosserat.md#rate-dependence): the logarithmic form (mu_I_ref, mu_I_slope,
    // I_ref, I_min, I_max) or the Jop form (mu_I_s, mu_I_2, I_0); with none of them the layer is rate-independent.
    {"mu_I_ref", K::kDouble, "", 0, 2, kOpen, kClosed, "", "", "", "logarithmic mu(I): mu at I_ref"},
    {"mu_I_slope", K::kDouble, "", -2, 2, kClosed, kClosed, "", "", "", "logarithmic mu(I): d mu / d ln I"},
    {"I_ref", K::kDouble, "", 0, 10, kOpen, kClosed, "", "", "", "logarithmic mu(I): reference inertial number"},
    {"mu_I_s", K::kDouble, "", 0, 2, kOpen, kClosed, "", "", "", "Jop mu(I): quasi-static friction"},
    {"mu_I_2", K::kDouble, "", 0, 2, kOpen, kClosed, "", "", "", "Jop mu(I): friction at large I"},
    {"I_0", K::kDouble, "", 0, 1e3, kOpen, kClosed, "", "", "", "Jop mu(I): inertial number scale"},
    {"I_min", K::kDouble, "", 0, 10, kClosed, kClosed, "", "", "", "mu(I): smallest I fitted (logarithmic: held below)"},
    {"I_max", K::kDouble, "", 0, 10, kOpen, kClosed, "", "", "", "mu(I): largest I fitted (logarithmic: held above)"},
    {"mu_rho", K::kDouble, "", 0, 100, kOpen, kClosed, "", "", "", "rolling friction of the two-mechanism form"},
    {"spin_ratio_plates", K::kDouble, "", 0, 10, kClosed, kClosed, "", "", "", "plate spin over the layer's largest; below 0.3: locked"},
};

// Solver settings (the TOML file); their defaults are SolverSettings' initial values.
constexpr KeyDecl kSolverKeys[] = {
    {"mesh.cells", K::kInteger, "", 4, 1e6, kClosed, kClosed, "", "", "", "number of elements; default H0 / (R/4), at least 40"},
    {"loading.strain_max", K::kDouble, "", 0, 100, kOpen, kClosed, "", "", "", "one stage to this strain U/H0"},
    {"loading.velocity", K::kDouble, "m/s", 0, 1e3, kOpen, kClosed, "", "", "", "plate speed (pseudo-time only)"},
    {"loading.dgamma", K::kDouble, "", 0, 0.1, kOpen, kClosed, "", "", "", "initial strain step"},
    {"loading.dgamma_min", K::kDouble, "", 0, 0.1, kOpen, kClosed, "", "", "", "smallest step, at most dgamma"},
    {"loading.dgamma_max", K::kDouble, "", 0, 1, kOpen, kClosed, "", "", "", "largest step, at least dgamma"},
    {"loading.profiles_at", K::kDoubleList, "", 0, 100, kClosed, kClosed, "", "", "", "strains of profile output"},
    {"material.friction_law", K::kString, "", 0, 0, kClosed, kClosed, "exponential|linear", "", "", "friction law"},
    {"material.mu_hardening", K::kDouble, "", -100, 100, kClosed, kClosed, "", "", "", "linear law slope"},
    {"material.mu_floor", K::kDouble, "", 0, 2, kClosed, kClosed, "", "", "", "linear law floor"},
    {"material.dilatancy_law", K::kString, "", 0, 0, kClosed, kClosed, "exponential|constant", "", "", "dilatancy law"},
    {"material.cohesion", K::kDouble, "Pa", 0, 1e9, kClosed, kClosed, "", "", "", "cohesion"},
    {"material.bending", K::kString, "", 0, 0, kClosed, kClosed, "conventional|roll", "", "",
     "bending modulus: conventional M = 4 G R^2, or roll M = M_roll"},
    {"material.mechanisms", K::kString, "", 0, 0, kClosed, kClosed, "auto|single|two", "", "",
     "plastic mechanisms: single surface (auto), or sliding and rolling (two, needs mu_rho)"},
    {"material.classical", K::kBool, "", 0, 0, kClosed, kClosed, "", "", "", "R = 0 limit (no couple stress)"},
    {"material.normal_stress", K::kDouble, "Pa", 0, 1e10, kOpen, kClosed, "", "", "", "overrides params.json P"},
    {"material.height", K::kDouble, "m", 0, 10, kOpen, kClosed, "", "", "", "overrides params.json H0"},
    {"boundary.rotation", K::kString, "", 0, 0, kClosed, kClosed, "auto|locked|follow|free|ratio", "", "",
     "rotation condition at both plates (auto: from eta_omega)"},
    {"imperfection.amplitude", K::kDouble, "", 0, 0.5, kClosed, kClosed, "", "", "", "relative mu_peak reduction"},
    {"imperfection.position", K::kDouble, "", 0, 1, kClosed, kClosed, "", "", "", "centre as a fraction of H0"},
    {"imperfection.width", K::kDouble, "m", 0, 10, kClosed, kClosed, "", "", "", "standard deviation; 0: 2 R"},
    {"solver.rtol", K::kDouble, "", 0, 1e-2, kOpen, kClosed, "", "", "", "SNES relative tolerance"},
    {"solver.atol", K::kDouble, "Pa", 0, 1e9, kClosed, kClosed, "", "", "", "SNES absolute tolerance; 0: 1e-11 P"},
    {"solver.max_iterations", K::kInteger, "", 1, 1000, kClosed, kClosed, "", "", "", "Newton iterations per solve"},
    {"solver.max_steps", K::kInteger, "", 1, 1e15, kClosed, kClosed, "", "", "", "hard cap on committed steps"},
    {"output.hdf5", K::kBool, "", 0, 0, kClosed, kClosed, "", "", "", "write cosserat.h5"},
    {"output.vtk", K::kBool, "", 0, 0, kClosed, kClosed, "", "", "", "write profiles_*.vtr and profiles.pvd"},
};

// Keys of one [[loading.stage]] entry.
constexpr KeyDecl kStageKeys[] = {
    {"loading.stage.strain", K::kDouble, "", -100, 100, kClosed, kClosed, "", kRequired, "", "target strain U/H0"},
    {"loading.stage.velocity", K::kDouble, "m/s", 0, 1e3, kOpen, kClosed, "", "", "", "plate speed; default loading.velocity"},
};

// Keys of the params.json format that the layer does not use (accepted silently).
const std::set<std::string>& Informational() {
  static const std::set<std::string> keys = {
      "r_mean", "inertial_number", "gamma_peak", "mu_dp", "G_voigt", "Gc_voigt", "M_std", "zeta_r",
      "chi_r", "chi_r_plastic", "chi_v", "g1", "g2", "g3", "g4", "t_b", "y_c", "couple_ratio",
      "t_b_over_d50", "K0_x", "K0_z", "eta_omega_bottom", "eta_omega_top", "inertial_number_band",
      "mu_roll_dem"};
  return keys;
}

}  // namespace

std::span<const KeyDecl> ParamsJsonKeys() { return kParamsKeys; }
std::span<const KeyDecl> SolverSettingsKeys() { return kSolverKeys; }
std::span<const KeyDecl> SolverStageKeys() { return kStageKeys; }

ParamsFile LoadParams(const std::string& path, std::vector<std::string>* warnings) {
  ParamsFile out;
  out.source = path;
  const nlohmann::json j = ParseJsonFile(path, "a readable parameter file (JSON)");
  if (!j.is_object()) ThrowInput(path, "", "", "the top level must be an object of parameter entries");
  // The params.json that `gouge homogenize` writes keeps the entries under "parameters" (beside
  // "schema" and "source") with "standard_error"; a hand-written file may give them at the top level.
  const nlohmann::json& root = j.contains("parameters") && j["parameters"].is_object() ? j["parameters"] : j;
  KeyValues checked(kParamsKeys);
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string& key = it.key();
    double factor = 1.0;
    const KeyDecl* d = FindKey(kParamsKeys, key, &factor, /*use_aliases=*/false);
    if (d == nullptr) {
      if (!Informational().count(key) && key.rfind("_", 0) != 0 && key != "meta" && warnings)
        warnings->push_back(path + ": unknown key '" + key + "' ignored");
      continue;
    }
    const nlohmann::json& e = it.value();
    if (e.is_object() && e.contains("value") && e["value"].is_null()) continue;  // not measured: as absent
    ParamEntry entry;
    const nlohmann::json* v = &e;
    if (e.is_object()) {
      if (!e.contains("value")) ThrowInput(path, key + ".value", "(missing)", AllowedText(*d));
      v = &e["value"];
      if (e.contains("stderr") && e["stderr"].is_number()) entry.stderr_ = e["stderr"].get<double>();
      if (e.contains("standard_error") && e["standard_error"].is_number())
        entry.stderr_ = e["standard_error"].get<double>();
      if (e.contains("unit")) {
        if (!e["unit"].is_string()) ThrowInput(path, key + ".unit", e["unit"].dump(), "a string");
        entry.unit = e["unit"].get<std::string>();
        const std::string want = d->unit;
        const bool dimensionless = want.empty() && (entry.unit.empty() || entry.unit == "-" || entry.unit == "1");
        if (!dimensionless && entry.unit != want)
          ThrowInput(path, key + ".unit", entry.unit, want.empty() ? "dimensionless: \"-\", \"1\" or \"\"" : "unit " + want);
      }
    }
    KeyValue value = CheckValue(*d, RawFromJson(*v), 1.0, path, key);
    entry.value = value.number;
    checked.Add(std::move(value), key);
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
  checked.CheckRequired(path);
  if (out.Get("mu_ss") > out.Get("mu_peak"))
    ThrowInput(path, "mu_ss", FormatValue(out.Get("mu_ss")), "at most mu_peak = " + FormatValue(out.Get("mu_peak")));
  if (out.Get("mu_ss") < out.Get("mu_peak") && !out.Has("softening"))
    ThrowInput(path, "softening", "(missing)", "required when mu_ss < mu_peak: " + AllowedText(DeclOf(kParamsKeys, "softening")));
  if (out.Get("beta_peak", 0.0) >= out.Get("mu_ss"))
    ThrowInput(path, "beta_peak", FormatValue(out.Get("beta_peak")),
               "below mu_ss = " + FormatValue(out.Get("mu_ss")) + " (non-negative dissipation)");
  const double h1 = out.Get("h1", 2.0 / 3.0), h2 = out.Get("h2", -1.0 / 6.0);
  const double h3 = out.Get("h3", 2.0 / 3.0), h4 = out.Get("h4", -1.0 / 6.0);
  if (!(h1 + h2 > 0) || !(h1 - h2 > 0)) ThrowInput(path, "h1/h2", FormatValue(h1) + "/" + FormatValue(h2), "h1 + h2 > 0 and h1 - h2 > 0");
  if (!(h3 + h4 > 0) || !(h3 - h4 > 0)) ThrowInput(path, "h3/h4", FormatValue(h3) + "/" + FormatValue(h4), "h3 + h4 > 0 and h3 - h4 > 0");
  return out;
}

namespace {

// The settings' fields by key: the one list that reading the file and checking the settings walk.
// `s` is SolverSettings or const SolverSettings.
template <class Settings, class Visit>
void ForEachSetting(Settings& s, Visit&& visit) {
  visit("mesh.cells", s.cells);
  visit("loading.strain_max", s.strain_max);
  visit("loading.velocity", s.velocity);
  visit("loading.dgamma", s.control.dgamma);
  visit("loading.dgamma_min", s.control.dgamma_min);
  visit("loading.dgamma_max", s.control.dgamma_max);
  visit("loading.profiles_at", s.profiles_at);
  visit("material.friction_law", s.friction_law);
  visit("material.mu_hardening", s.mu_hardening);
  visit("material.mu_floor", s.mu_floor);
  visit("material.dilatancy_law", s.dilatancy_law);
  visit("material.cohesion", s.cohesion);
  visit("material.bending", s.bending);
  visit("material.mechanisms", s.mechanisms);
  visit("material.classical", s.classical);
  visit("material.normal_stress", s.normal_stress);
  visit("material.height", s.height);
  visit("boundary.rotation", s.rotation);
  visit("imperfection.amplitude", s.imperfection);
  visit("imperfection.position", s.imperfection_y0);
  visit("imperfection.width", s.imperfection_width);
  visit("solver.rtol", s.rtol);
  visit("solver.atol", s.atol);
  visit("solver.max_iterations", s.max_iterations);
  visit("solver.max_steps", s.control.max_steps);
  visit("output.hdf5", s.write_hdf5);
  visit("output.vtk", s.write_vtk);
}

void Assign(const KeyValue& v, double* dst) { *dst = v.number; }
void Assign(const KeyValue& v, int* dst) { *dst = static_cast<int>(v.integer); }
void Assign(const KeyValue& v, long* dst) { *dst = static_cast<long>(v.integer); }
void Assign(const KeyValue& v, bool* dst) { *dst = v.boolean; }
void Assign(const KeyValue& v, std::string* dst) { *dst = v.text; }
void Assign(const KeyValue& v, std::vector<double>* dst) { *dst = v.list; }

// Keys whose 0 means "not set": the value then comes from params.json or from R.
bool ZeroMeansUnset(const std::string& key) {
  return key == "mesh.cells" || key == "material.normal_stress" || key == "material.height" ||
         key == "loading.strain_max" || key == "loading.velocity";
}

void Check(const KeyDecl& d, double v, const std::string& src) {
  if (v == 0 && ZeroMeansUnset(d.path)) return;
  CheckNumber(d, v, src);
}
void Check(const KeyDecl& d, int v, const std::string& src) { Check(d, static_cast<double>(v), src); }
void Check(const KeyDecl& d, long v, const std::string& src) { Check(d, static_cast<double>(v), src); }
void Check(const KeyDecl&, bool, const std::string&) {}
void Check(const KeyDecl& d, const std::string& v, const std::string& src) {
  RawValue raw;
  raw.type = RawValue::Type::kString;
  raw.text = raw.written = v;
  (void)CheckValue(d, raw, 1.0, src, d.path);
}
void Check(const KeyDecl& d, const std::vector<double>& v, const std::string& src) {
  for (double x : v) CheckNumber(d, x, src);
}

}  // namespace

SolverSettings LoadSolverSettings(const std::string& path) {
  SolverSettings s;
  s.source = path;
  const toml::value root = ParseTomlFile(path);
  if (!root.is_table()) ThrowInput(path, "", "", "the top level must be a table");
  KeyValues kv(kSolverKeys);
  ReadTomlKeys(root, "", path, kv, {"loading.stage"});
  ForEachSetting(s, [&](const char* key, auto& field) {
    if (kv.Has(key)) Assign(kv.At(key), &field);
  });
  if (!kv.Has("loading.dgamma_max")) s.control.dgamma_max = s.control.dgamma;
  if (root.contains("loading") && root.at("loading").contains("stage")) {
    const toml::value& v = root.at("loading").at("stage");
    if (!v.is_array()) ThrowInput(WhereInToml(path, v), "loading.stage", WrittenToml(v), "an array of tables [[loading.stage]]");
    for (const auto& st : v.as_array()) {
      if (!st.is_table()) ThrowInput(WhereInToml(path, st), "loading.stage", WrittenToml(st), "tables with strain (and velocity)");
      KeyValues entry(kStageKeys);
      ReadTomlKeys(st, "loading.stage", path, entry);
      entry.CheckRequired(WhereInToml(path, st));
      // 0: the velocity MakeSetup resolves ([loading] velocity, else params.json V)
      s.stages.push_back(Stage{entry.At("loading.stage.strain").number, entry.NumberOr("loading.stage.velocity", s.velocity)});
    }
  }
  ValidateSettings(s);
  return s;
}

void ValidateSettings(const SolverSettings& s) {
  const std::string& src = s.source;
  ForEachSetting(s, [&](const char* key, const auto& field) { Check(DeclOf(kSolverKeys, key), field, src); });
  if (s.control.dgamma_min > s.control.dgamma)
    ThrowInput(src, "loading.dgamma_min", FormatValue(s.control.dgamma_min), "at most loading.dgamma = " + FormatValue(s.control.dgamma));
  if (s.control.dgamma_max < s.control.dgamma)
    ThrowInput(src, "loading.dgamma_max", FormatValue(s.control.dgamma_max), "at least loading.dgamma = " + FormatValue(s.control.dgamma));
  for (const Stage& st : s.stages) {
    CheckNumber(DeclOf(kStageKeys, "loading.stage.strain"), st.strain, src);
    if (st.velocity != 0) CheckNumber(DeclOf(kStageKeys, "loading.stage.velocity"), st.velocity, src);
  }
}

namespace {

// The mu(I) law of the record, if it gives one (all keys of one form, with rho_s and d50).
void ResolveRateLaw(const ParamsFile& p, Material* m) {
  const bool log_form = p.Has("mu_I_ref") || p.Has("mu_I_slope") || p.Has("I_ref");
  const bool jop_form = p.Has("mu_I_s") || p.Has("mu_I_2") || p.Has("I_0");
  if (!log_form && !jop_form) return;
  if (log_form && jop_form)
    ThrowInput(p.source, "mu_I_ref/mu_I_s", "both", "one mu(I) form: logarithmic (mu_I_ref, mu_I_slope, I_ref) or Jop (mu_I_s, mu_I_2, I_0)");
  const std::vector<const char*> need = log_form ? std::vector<const char*>{"mu_I_ref", "mu_I_slope", "I_ref", "I_min", "I_max", "rho_s"}
                                                 : std::vector<const char*>{"mu_I_s", "mu_I_2", "I_0", "rho_s"};
  for (const char* k : need) {
    if (!p.Has(k)) ThrowInput(p.source, k, "(missing)", std::string("required by the mu(I) law: ") + AllowedText(DeclOf(kParamsKeys, k)));
  }
  MuOfI& law = m->mu_of_i;
  if (log_form) {
    law.form = MuOfI::Form::kLogarithmic;
    law.mu_ref = p.Get("mu_I_ref");
    law.slope = p.Get("mu_I_slope");
    law.i_ref = p.Get("I_ref");
    law.i_min = p.Get("I_min");
    law.i_max = p.Get("I_max");
    if (!(law.i_min > 0) || !(law.i_max >= law.i_min))
      ThrowInput(p.source, "I_min", FormatValue(law.i_min), "> 0 and at most I_max = " + FormatValue(law.i_max));
  } else {
    law.form = MuOfI::Form::kJop;
    law.mu_s = p.Get("mu_I_s");
    law.mu_2 = p.Get("mu_I_2");
    law.i0 = p.Get("I_0");
  }
  m->rate_law = true;
  m->rho_s = p.Get("rho_s");
  m->d50 = p.Get("d50");
}

}  // namespace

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
  ResolveRateLaw(p, &m);
  // Sliding and rolling as two mechanisms (docs/theory/cosserat.md#sliding-and-rolling-mechanisms).
  if (s.mechanisms == "two" && !p.Has("mu_rho"))
    ThrowInput(p.source, "mu_rho", "(missing)", "required with [material] mechanisms = \"two\"");
  // auto is the single surface: with softening sliding, a rolling surface of constant mu_rho caps the
  // couple stress where it yields and the layer loses the length that regularises the band (the solve
  // then stops at a snap-back); two is asked for explicitly.
  m.two_mechanism = !m.Classical() && s.mechanisms == "two";
  if (m.two_mechanism) m.mu_rho = p.Get("mu_rho");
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
    // grains that barely spin at the plates, against the layer's largest spin, are locked whatever
    // W_z / Omega_dot_z says there (a ratio of two small numbers where the grains move with a plate)
    if (p.Has("spin_ratio_plates") && p.Get("spin_ratio_plates") < 0.3) bc = RotationBc::kLocked;
    else if (eta < 0.3) bc = RotationBc::kLocked;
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
  // The loading: the settings where given, else the stage that params.json describes, else defaults.
  const double velocity = s.velocity > 0 ? s.velocity : p.Get("V", 1e-5);
  const double strain_max = s.strain_max > 0 ? s.strain_max : p.Get("strain_stage", 1.0);
  if (stages) {
    *stages = s.stages.empty() ? std::vector<Stage>{Stage{strain_max, velocity}} : s.stages;
    for (Stage& st : *stages) {
      if (st.velocity == 0) st.velocity = velocity;
    }
  }
  return out;
}

}  // namespace gouge::cosserat
