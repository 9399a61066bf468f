#include "homogenize/parameter_export.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/input_error.h"
#include "common/json_input.h"

namespace gouge::homogenize {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string Range(const ParameterSpec& s) {
  return "[" + (std::isinf(s.min) ? std::string("-inf") : Num(s.min)) + ", " +
         (std::isinf(s.max) ? std::string("inf") : Num(s.max)) + "] " + s.unit;
}

nlohmann::json NumOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

const std::vector<ParameterSpec>& ParameterTable() {
  // docs/reference/params-json.md. Keys with two variants get a suffix (_band, _x/_z,
  // _bottom/_top). Required: what cosserat/ cannot run without.
  static const std::vector<ParameterSpec> table = {
      {"d50", "m", 1e-9, 1.0, true, "median grain diameter"},
      {"r_mean", "m", 1e-9, 1.0, false, "mean grain radius"},
      {"R", "m", 1e-9, 1.0, true, "internal length, default d50/2"},
      {"inertial_number", "1", 0.0, 10.0, false, "V d50 sqrt(rho_s/P) / H (plate)"},
      {"inertial_number_band", "1", 0.0, 10.0, false, "<gamma_dot>_b d50 sqrt(rho_s/P) (band)"},
      {"mu_peak", "1", 0.0, 5.0, false, "max tau/sigma_n"},
      {"mu_ss", "1", 0.0, 5.0, true, "steady tau/sigma_n"},
      {"gamma_peak", "1", 0.0, kInf, false, "strain at the peak"},
      {"mu_dp", "1", 0.0, 5.0, false, "<tau_inv>_b / <p>_b (Drucker-Prager friction)"},
      {"beta_peak", "1", -2.0, 2.0, false, "peak dilatancy dH/dU"},
      {"beta_decay", "1", 0.0, kInf, false, "strain scale gamma_beta of the dilatancy decay"},
      {"softening", "1", 0.0, kInf, false, "strain scale gamma_s of the friction softening (band-local)"},
      {"K0_x", "1", 0.0, 10.0, false, "sigma_xx/sigma_yy after confinement"},
      {"K0_z", "1", 0.0, 10.0, false, "sigma_zz/sigma_yy after confinement"},
      {"G", "Pa", 0.0, 1e13, false, "measured shear modulus (initial slope of tau vs gamma)"},
      {"K", "Pa", 0.0, 1e13, false, "measured bulk modulus dP/d eps_v in confinement"},
      {"G_voigt", "Pa", 0.0, 1e14, false, "affine Cosserat contact estimate of G"},
      {"Gc_voigt", "Pa", 0.0, 1e14, false, "affine estimate of the Cosserat shear modulus"},
      {"Gc", "Pa", 0.0, 1e13, false, "G Gc_voigt / G_voigt (fallback G/2)"},
      {"M_roll", "N", 0.0, 1e12, false, "affine rolling-spring bending modulus scaled by G/G_voigt"},
      {"M_std", "N", 0.0, 1e12, false, "conventional bending modulus 4 G R^2"},
      {"zeta_r", "1", 0.0, 100.0, false, "<|mu_zy|>_b / (R <p>_b)"},
      {"mu_rho", "1", 0.0, 100.0, false, "<tau_m>_b / <p>_b (rolling friction of the two-mechanism yield)"},
      {"chi_r", "1", 0.0, 1.0, false, "rolling dissipation fraction"},
      {"chi_r_plastic", "1", 0.0, 1.0, false, "plastic rolling fraction"},
      {"chi_v", "1", 0.0, 1.0, false, "viscous dissipation fraction"},
      {"eta_omega_bottom", "1", -100.0, 100.0, false, "W_z / Omega_dot_z at y_b + d50"},
      {"eta_omega_top", "1", -100.0, 100.0, false, "W_z / Omega_dot_z at y_t - d50"},
      {"h1", "1", -10.0, 10.0, false, "invariant coefficient"},
      {"h2", "1", -10.0, 10.0, false, "invariant coefficient"},
      {"h3", "1", -10.0, 10.0, false, "invariant coefficient"},
      {"h4", "1", -10.0, 10.0, false, "invariant coefficient"},
      {"g1", "1", -10.0, 10.0, false, "dual coefficient"},
      {"g2", "1", -10.0, 10.0, false, "dual coefficient"},
      {"g3", "1", -10.0, 10.0, false, "dual coefficient"},
      {"g4", "1", -10.0, 10.0, false, "dual coefficient"},
      {"t_b", "m", 0.0, 1.0, false, "band thickness (erf fit of particle velocities)"},
      {"t_b_over_d50", "1", 0.0, 1e4, false, "band thickness over d50"},
      {"y_c", "m", -kInf, kInf, false, "band centre"},
      {"couple_ratio", "1", 0.0, 100.0, false, "<tau_m>_b / <tau_s>_b"},
      {"mu_roll_dem", "1", 0.0, 10.0, false, "DEM rolling friction coefficient mu_r (alongside zeta_r)"},
  };
  return table;
}

const ParameterSpec* FindSpec(const std::string& key) {
  for (const auto& s : ParameterTable()) {
    if (key == s.key) return &s;
  }
  return nullptr;
}

void ParameterSet::Set(const std::string& key, double value, double se, const Provenance& prov) {
  const ParameterSpec* spec = FindSpec(key);
  if (!spec) throw InputError("params", key, Num(value), "a key of docs/reference/params-json.md (see ParameterTable)");
  entries_[key] = Parameter{value, se, spec->unit, prov};
}

const Parameter& ParameterSet::Get(const std::string& key) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) throw InputError("params", key, "", "present");
  return it->second;
}

nlohmann::json ToJson(const ParameterSet& p) {
  nlohmann::json j;
  j["schema"] = kParamsSchema;
  j["source"] = p.source();
  nlohmann::json& params = j["parameters"] = nlohmann::json::object();
  for (const auto& spec : ParameterTable()) {
    const auto it = p.entries().find(spec.key);
    if (it == p.entries().end()) continue;
    const Parameter& e = it->second;
    nlohmann::json& o = params[spec.key];
    o["value"] = NumOrNull(e.value);
    o["standard_error"] = NumOrNull(e.standard_error);
    o["unit"] = e.unit;
    o["window"] = {{"stage", e.provenance.stage},
                   {"strain_begin", NumOrNull(e.provenance.strain_begin)},
                   {"strain_end", NumOrNull(e.provenance.strain_end)}};
    o["provenance"] = {{"runs", e.provenance.runs}, {"seeds", e.provenance.seeds}, {"method", e.provenance.method}};
  }
  return j;
}

ParameterSet FromJson(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source, "", "", "a JSON object");
  if (!j.contains("schema") || !j["schema"].is_string() || j["schema"].get<std::string>() != kParamsSchema) {
    throw InputError(source, "schema", j.contains("schema") ? j["schema"].dump() : "(missing)", kParamsSchema);
  }
  if (!j.contains("parameters") || !j["parameters"].is_object()) {
    throw InputError(source, "parameters", j.contains("parameters") ? j["parameters"].dump() : "(missing)",
                     "an object of key: {value, standard_error, unit, window, provenance}");
  }
  ParameterSet p;
  if (j.contains("source")) p.source() = j["source"];
  for (const auto& [key, o] : j["parameters"].items()) {
    const ParameterSpec* spec = FindSpec(key);
    const std::string where = "parameters." + key;
    if (!spec) throw InputError(source, where, "", "a key of docs/reference/params-json.md");
    if (!o.is_object()) throw InputError(source, where, o.dump(), "an object");
    if (!o.contains("value") || !o["value"].is_number()) {
      throw InputError(source, where + ".value", o.contains("value") ? o["value"].dump() : "(missing)",
                       "a number in " + Range(*spec));
    }
    const double v = o["value"].get<double>();
    if (!std::isfinite(v) || v < spec->min || v > spec->max) {
      throw InputError(source, where + ".value", Num(v), Range(*spec));
    }
    if (!o.contains("unit") || !o["unit"].is_string() || o["unit"].get<std::string>() != spec->unit) {
      throw InputError(source, where + ".unit", o.contains("unit") ? o["unit"].dump() : "(missing)",
                       std::string("\"") + spec->unit + "\"");
    }
    double se = kNaN;
    if (o.contains("standard_error") && !o["standard_error"].is_null()) {
      if (!o["standard_error"].is_number() || o["standard_error"].get<double>() < 0.0) {
        throw InputError(source, where + ".standard_error", o["standard_error"].dump(), ">= 0 or null");
      }
      se = o["standard_error"].get<double>();
    }
    Provenance prov;
    if (o.contains("window") && o["window"].is_object()) {
      const auto& w = o["window"];
      if (w.contains("stage") && w["stage"].is_number_integer()) prov.stage = w["stage"].get<int>();
      if (w.contains("strain_begin") && w["strain_begin"].is_number()) prov.strain_begin = w["strain_begin"].get<double>();
      if (w.contains("strain_end") && w["strain_end"].is_number()) prov.strain_end = w["strain_end"].get<double>();
      if (prov.strain_end < prov.strain_begin) {
        throw InputError(source, where + ".window", w.dump(), "strain_end >= strain_begin");
      }
    }
    if (o.contains("provenance") && o["provenance"].is_object()) {
      const auto& pv = o["provenance"];
      if (pv.contains("runs")) prov.runs = pv["runs"].get<std::vector<std::string>>();
      if (pv.contains("seeds")) prov.seeds = pv["seeds"].get<std::vector<int>>();
      if (pv.contains("method")) prov.method = pv["method"].get<std::string>();
    }
    p.Set(key, v, se, prov);
  }
  for (const auto& spec : ParameterTable()) {
    if (spec.required && !p.Has(spec.key)) {
      throw InputError(source, std::string("parameters.") + spec.key, "(missing)", std::string("required: ") + spec.help);
    }
  }
  return p;
}

void WriteParams(const std::string& path, const ParameterSet& p) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw InputError(path, "", "", "a writable path");
    out << ToJson(p).dump(2) << "\n";
    if (!out) throw InputError(path, "", "", "a writable path (write failed)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError(path, "", "", "rename from " + tmp + " failed");
}

ParameterSet ReadParams(const std::string& path) {
  return FromJson(ParseJsonFile(path, "an existing, readable params.json"), path);
}

std::array<double, 4> DualCoefficients(const std::array<double, 4>& h) {
  // docs/theory/cosserat.md#plasticity: (g1 + g2)(h1 + h2) = 1 and (g1 - g2)(h1 - h2) = 1; same for 3, 4.
  std::array<double, 4> g{};
  for (int k = 0; k < 4; k += 2) {
    const double sp = 1.0 / (h[k] + h[k + 1]), sm = 1.0 / (h[k] - h[k + 1]);
    g[k] = 0.5 * (sp + sm);
    g[k + 1] = 0.5 * (sp - sm);
  }
  return g;
}

}  // namespace gouge::homogenize
