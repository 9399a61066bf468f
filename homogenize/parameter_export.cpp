#include "homogenize/parameter_export.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/input_error.h"
#include "common/json_input.h"
#include "common/json_keys.h"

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

nlohmann::json NumOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

constexpr bool kClosed = false;
using K = KeyKind;

// The params.json format (docs/reference/params-json.md): every key with its unit ("" = dimensionless,
// written "1") and allowed closed range, in output order. Keys with two variants get a suffix (_band, _x/_z, _bottom/_top). Required:
// what cosserat/ cannot run without.
constexpr KeyDecl kParameterKeys[] = {
    {"d50", K::kDouble, "m", 1e-9, 1.0, kClosed, kClosed, "", kRequired, "", "median grain diameter"},
    {"r_mean", K::kDouble, "m", 1e-9, 1.0, kClosed, kClosed, "", "", "", "mean grain radius"},
    {"R", K::kDouble, "m", 1e-9, 1.0, kClosed, kClosed, "", kRequired, "", "internal length, default d50/2"},
    {"inertial_number", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "V d50 sqrt(rho_s/P) / H (plate)"},
    {"inertial_number_band", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "<gamma_dot>_b d50 sqrt(rho_s/P) (band)"},
    {"mu_peak", K::kDouble, "", 0.0, 5.0, kClosed, kClosed, "", "", "", "max tau/sigma_n"},
    {"mu_ss", K::kDouble, "", 0.0, 5.0, kClosed, kClosed, "", kRequired, "", "steady tau/sigma_n"},
    {"gamma_peak", K::kDouble, "", 0.0, kInf, kClosed, kClosed, "", "", "", "strain at the peak"},
    {"mu_dp", K::kDouble, "", 0.0, 5.0, kClosed, kClosed, "", "", "", "<tau_inv>_b / <p>_b (Drucker-Prager friction)"},
    {"beta_peak", K::kDouble, "", -2.0, 2.0, kClosed, kClosed, "", "", "", "peak dilatancy dH/dU"},
    {"beta_decay", K::kDouble, "", 0.0, kInf, kClosed, kClosed, "", "", "", "strain scale gamma_beta of the dilatancy decay"},
    {"softening", K::kDouble, "", 0.0, kInf, kClosed, kClosed, "", "", "", "strain scale gamma_s of the friction softening (band-local)"},
    {"K0_x", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "sigma_xx/sigma_yy after confinement"},
    {"K0_z", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "sigma_zz/sigma_yy after confinement"},
    {"G", K::kDouble, "Pa", 0.0, 1e13, kClosed, kClosed, "", "", "", "measured shear modulus (initial slope of tau vs gamma)"},
    {"K", K::kDouble, "Pa", 0.0, 1e13, kClosed, kClosed, "", "", "", "measured bulk modulus dP/d eps_v in confinement"},
    {"G_voigt", K::kDouble, "Pa", 0.0, 1e14, kClosed, kClosed, "", "", "", "affine Cosserat contact estimate of G"},
    {"Gc_voigt", K::kDouble, "Pa", 0.0, 1e14, kClosed, kClosed, "", "", "", "affine estimate of the Cosserat shear modulus"},
    {"Gc", K::kDouble, "Pa", 0.0, 1e13, kClosed, kClosed, "", "", "", "G Gc_voigt / G_voigt (fallback G/2)"},
    {"M_roll", K::kDouble, "N", 0.0, 1e12, kClosed, kClosed, "", "", "", "affine rolling-spring bending modulus scaled by G/G_voigt"},
    {"M_std", K::kDouble, "N", 0.0, 1e12, kClosed, kClosed, "", "", "", "conventional bending modulus 4 G R^2"},
    {"zeta_r", K::kDouble, "", 0.0, 100.0, kClosed, kClosed, "", "", "", "<|mu_zy|>_b / (R <p>_b)"},
    {"mu_rho", K::kDouble, "", 0.0, 100.0, kClosed, kClosed, "", "", "", "<tau_m>_b / <p>_b (rolling friction of the two-mechanism yield)"},
    {"chi_r", K::kDouble, "", 0.0, 1.0, kClosed, kClosed, "", "", "", "rolling dissipation fraction"},
    {"chi_r_plastic", K::kDouble, "", 0.0, 1.0, kClosed, kClosed, "", "", "", "plastic rolling fraction"},
    {"chi_v", K::kDouble, "", 0.0, 1.0, kClosed, kClosed, "", "", "", "viscous dissipation fraction"},
    {"eta_omega_bottom", K::kDouble, "", -100.0, 100.0, kClosed, kClosed, "", "", "", "W_z / Omega_dot_z at y_b + d50"},
    {"eta_omega_top", K::kDouble, "", -100.0, 100.0, kClosed, kClosed, "", "", "", "W_z / Omega_dot_z at y_t - d50"},
    {"h1", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "invariant coefficient"},
    {"h2", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "invariant coefficient"},
    {"h3", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "invariant coefficient"},
    {"h4", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "invariant coefficient"},
    {"g1", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "dual coefficient"},
    {"g2", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "dual coefficient"},
    {"g3", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "dual coefficient"},
    {"g4", K::kDouble, "", -10.0, 10.0, kClosed, kClosed, "", "", "", "dual coefficient"},
    {"t_b", K::kDouble, "m", 0.0, 1.0, kClosed, kClosed, "", "", "", "band thickness (erf fit of particle velocities)"},
    {"t_b_over_d50", K::kDouble, "", 0.0, 1e4, kClosed, kClosed, "", "", "", "band thickness over d50"},
    {"y_c", K::kDouble, "m", -kInf, kInf, kClosed, kClosed, "", "", "", "band centre"},
    {"couple_ratio", K::kDouble, "", 0.0, 100.0, kClosed, kClosed, "", "", "", "<tau_m>_b / <tau_s>_b"},
    {"mu_roll_dem", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "DEM rolling friction coefficient mu_r (alongside zeta_r)"},
    // The problem the stage solved, so that `gouge cosserat params.json` solves the same layer.
    {"H0", K::kDouble, "m", 0.0, 10.0, kClosed, kClosed, "", "", "", "layer height at the start of the stage"},
    {"P", K::kDouble, "Pa", 0.0, 1e10, kClosed, kClosed, "", "", "", "normal stress the plates hold"},
    {"V", K::kDouble, "m/s", 0.0, 1e3, kClosed, kClosed, "", "", "", "plate speed of the stage"},
    {"strain_stage", K::kDouble, "", 0.0, 1e3, kClosed, kClosed, "", "", "", "shear strain U/H0 the stage applies"},
    {"rho_s", K::kDouble, "kg/m^3", 0.0, 1e16, kClosed, kClosed, "", "", "", "grain density (inertial number)"},
    // The rate law mu(I) over the run's steady stages (homogenize/mu_of_i_fit.h), when the data choose one.
    {"mu_I_ref", K::kDouble, "", 0.0, 5.0, kClosed, kClosed, "", "", "", "logarithmic mu(I): mu at I_ref"},
    {"mu_I_slope", K::kDouble, "", -5.0, 5.0, kClosed, kClosed, "", "", "", "logarithmic mu(I): d mu / d ln I"},
    {"I_ref", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "logarithmic mu(I): reference inertial number"},
    {"mu_I_s", K::kDouble, "", 0.0, 5.0, kClosed, kClosed, "", "", "", "Jop mu(I): quasi-static friction mu_s"},
    {"mu_I_2", K::kDouble, "", 0.0, 5.0, kClosed, kClosed, "", "", "", "Jop mu(I): limit mu_2 at large I"},
    {"I_0", K::kDouble, "", 0.0, 1e3, kClosed, kClosed, "", "", "", "Jop mu(I): inertial number scale I0"},
    {"I_min", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "mu(I): smallest inertial number fitted"},
    {"I_max", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "mu(I): largest inertial number fitted"},
    {"spin_ratio_plates", K::kDouble, "", 0.0, 10.0, kClosed, kClosed, "", "", "", "|W_z| one d50 inside the plates over the largest |W_z|"},
    {"eta_roll_dem", K::kDouble, "", 0.0, 100.0, kClosed, kClosed, "", "", "", "DEM rolling damping ratio eta_r (scene)"},
    {"eta_roll_eff", K::kDouble, "", 0.0, 100.0, kClosed, kClosed, "", "", "",
     "rolling damping ratio the dashpot scheme applies at the step, eta_r C_eff / C_r"},
};

}  // namespace

std::span<const KeyDecl> ParameterTable() { return kParameterKeys; }

std::string UnitOf(const KeyDecl& d) { return std::string(d.unit).empty() ? "1" : d.unit; }

void ParameterSet::Set(const std::string& key, double value, double se, const Provenance& prov) {
  double factor = 1.0;
  const KeyDecl* spec = FindKey(ParameterTable(), key, &factor, /*use_aliases=*/false);
  if (!spec) ThrowUnknownKey(ParameterTable(), key, "params", Num(value));
  entries_[key] = Parameter{value, se, UnitOf(*spec), prov};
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
    const auto it = p.entries().find(spec.path);
    if (it == p.entries().end()) continue;
    const Parameter& e = it->second;
    nlohmann::json& o = params[spec.path];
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
    double factor = 1.0;
    const KeyDecl* spec = FindKey(ParameterTable(), key, &factor, /*use_aliases=*/false);
    const std::string where = "parameters." + key;
    if (!spec) ThrowUnknownKey(ParameterTable(), key, source, "", "parameters.");
    if (!o.is_object()) throw InputError(source, where, o.dump(), "an object");
    if (!o.contains("value")) throw InputError(source, where + ".value", "(missing)", AllowedText(*spec));
    const double v = CheckValue(*spec, RawFromJson(o["value"]), 1.0, source, where + ".value").number;
    if (!o.contains("unit") || !o["unit"].is_string() || o["unit"].get<std::string>() != UnitOf(*spec)) {
      throw InputError(source, where + ".unit", o.contains("unit") ? o["unit"].dump() : "(missing)",
                       "\"" + UnitOf(*spec) + "\"");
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
    if (spec.default_value == kRequired && !p.Has(spec.path)) {
      throw InputError(source, std::string("parameters.") + spec.path, "(missing)", std::string("required: ") + spec.help);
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
