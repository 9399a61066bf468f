// Scene parsing: TOML -> checked key/value map -> resolved Scene. Every problem becomes one InputError
// naming the file (and line), the key, the value and what is allowed.
#include "dem/scene.h"

#include <toml.hpp>

#include <algorithm>
#include <charconv>
#include <locale>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "common/constants.h"
#include "common/input_error.h"
#include "common/input_limits.h"
#include "dem/scene_checks.h"
#include "common/toml_input.h"
#include "common/toml_keys.h"
#include "dem/scene_schema.h"
#include "dem/time_step.h"

namespace gouge::dem {

namespace {

std::string FormatNumber(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// Writes doubles in their shortest form that reads back to the same bits (std::to_chars), so that a
// run resumed from its own scene.toml runs with exactly the numbers it started with.
class ExactDoublePut : public std::num_put<char> {
 protected:
  iter_type do_put(iter_type out, std::ios_base&, char, double v) const override {
    char buf[32];
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    return std::copy(buf, end, out);
  }
};

void Require(const KeyValues& m, const char* k, const std::string& source, const std::string& why) {
  if (!m.Has(k)) throw InputError(source, k, "(missing)", "required" + why);
}

// Effect gating: a key that belongs to an effect the scene did not enable is an error.
void CheckGates(const KeyValues& m, const Effects& e, const std::string& source) {
  for (const auto& d : SceneKeys()) {
    const std::string effect = d.needs;
    if (effect.empty() || !m.Has(d.path)) continue;
    const bool on = effect == "normal_damping"        ? e.normal_damping
                    : effect == "tangential_friction" ? e.tangential_friction
                    : effect == "rolling_resistance"  ? e.rolling_resistance
                    : effect == "rolling_damping"     ? e.rolling_damping
                    : effect == "gravity"             ? e.gravity
                                                      : true;
    if (!on) {
      const KeyValue& p = m.At(d.path);
      throw InputError(p.where, d.path, p.written,
                       "belongs to an effect the scene does not enable; set effects." + effect +
                           " = true or remove the key");
    }
  }
}

StageSpec ReadStage(const toml::value& entry, std::size_t k, const std::string& source,
                    double previous_stress, double dt_guess) {
  if (!entry.is_table()) {
    throw InputError(WhereInToml(source, entry), "stages[" + std::to_string(k) + "]", WrittenToml(entry),
                     "each [[stages]] entry must be a table");
  }
  KeyValues m(StageKeys());
  ReadTomlKeys(entry, "stages", source, m);
  const std::string name = "stages[" + std::to_string(k) + "]";
  if (!m.Has("stages.type")) {
    throw InputError(WhereInToml(source, entry), name + ".type", "(missing)", "required: compress or shear");
  }
  StageSpec s;
  const std::string type = m.At("stages.type").text;
  s.type = type == "shear" ? StageSpec::Type::kShear : StageSpec::Type::kCompress;
  for (const auto& d : StageKeys()) {
    const std::string gate = d.needs;
    if (gate.empty() || !m.Has(d.path)) continue;
    if (gate != type) {
      const KeyValue& p = m.At(d.path);
      throw InputError(p.where, name + std::string(d.path).substr(6), p.written,
                       "only allowed in a " + gate + " stage");
    }
  }
  if (s.type == StageSpec::Type::kCompress) {
    if (!m.Has("stages.normal_stress")) {
      throw InputError(WhereInToml(source, entry), name + ".normal_stress", "(missing)",
                       "required in a compress stage (Pa, or normal_stress_mpa)");
    }
    s.normal_stress = m.At("stages.normal_stress").number;
    s.tolerance = m.Number("stages.tolerance");
    s.settle_velocity = m.NumberOr("stages.settle_velocity", 0.0);  // 0: default filled in by the caller
    s.max_time = m.NumberOr("stages.max_time", 4.0e5 * dt_guess);
  } else {
    if (previous_stress <= 0.0) {
      throw InputError(WhereInToml(source, entry), name + ".type", "\"shear\"",
                       "a shear stage needs a compress stage before it (the servo target comes from it)");
    }
    for (const char* req : {"stages.velocity", "stages.strain"}) {
      if (!m.Has(req)) {
        throw InputError(WhereInToml(source, entry), name + std::string(req).substr(6), "(missing)",
                         "required in a shear stage");
      }
    }
    s.velocity = m.At("stages.velocity").number;
    s.strain = m.At("stages.strain").number;
    s.normal_stress = m.NumberOr("stages.normal_stress", previous_stress);
  }
  return s;
}

}  // namespace

double Scene::r_max() const { return *std::max_element(radii.begin(), radii.end()); }
double Scene::r_min() const { return *std::min_element(radii.begin(), radii.end()); }

double Scene::d50() const {
  // median by mass: sort classes by radius and find where the cumulative mass fraction crosses 1/2
  std::vector<std::size_t> order(radii.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return radii[a] < radii[b]; });
  double cum = 0.0;
  for (auto k : order) {
    cum += mass_fractions[k];
    if (cum >= 0.5 - 1e-12) return 2.0 * radii[k];
  }
  return 2.0 * r_max();
}

std::vector<int> GrainsPerClass(const Scene& scene) {
  const std::size_t n = scene.radii.size();
  std::vector<double> weight(n);
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    weight[k] = scene.mass_fractions[k] / std::pow(scene.radii[k], 3);
    sum += weight[k];
  }
  std::vector<int> counts(n);
  std::vector<std::pair<double, std::size_t>> remainders;
  int assigned = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double exact = scene.count * weight[k] / sum;
    counts[k] = static_cast<int>(std::floor(exact));
    assigned += counts[k];
    remainders.push_back({exact - counts[k], k});
  }
  std::sort(remainders.rbegin(), remainders.rend());  // largest remainder first
  for (std::size_t i = 0; assigned < scene.count; ++i, ++assigned) counts[remainders[i % n].second]++;
  return counts;
}

double SolidVolume(const Scene& scene) {
  const auto counts = GrainsPerClass(scene);
  double v = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) v += counts[k] * 4.0 / 3.0 * M_PI * std::pow(scene.radii[k], 3);
  return v;
}

double PackedHeight(const Scene& scene) { return SolidVolume(scene) / (scene.lx * scene.lz * kPackedSolidFraction); }

Scene ParseSceneText(const std::string& text, const std::string& source) {
  const toml::value root = ParseTomlText(text, source);
  if (!root.is_table()) throw InputError(source, "(document)", "", "a TOML table is expected");

  KeyValues m(SceneKeys());
  const toml::value* stages = nullptr;
  for (const auto& [key, value] : root.as_table()) {
    if (key == "stages") {
      if (!value.is_array()) {
        throw InputError(WhereInToml(source, value), "stages", WrittenToml(value),
                         "must be an array of tables ([[stages]] entries)");
      }
      stages = &value;
      continue;
    }
    if (!value.is_table()) {
      const std::string s = SuggestKey(SceneKeys(), key);
      throw InputError(WhereInToml(source, value), key, WrittenToml(value),
                       "keys belong in tables (" + TablesOf(SceneKeys()) + ", [[stages]])" +
                           (s.empty() ? std::string() : "; did you mean '" + s + "'?"));
    }
    ReadTomlKeys(value, key, source, m);
  }

  Scene s;
  s.source = source;
  s.name = m.Has("scene.name") ? m.At("scene.name").text : std::filesystem::path(source).stem().string();
  s.seed = static_cast<std::uint64_t>(m.Integer("scene.seed"));

  s.effects.normal_damping = m.Bool("effects.normal_damping");
  s.effects.tangential_friction = m.Bool("effects.tangential_friction");
  s.effects.rolling_resistance = m.Bool("effects.rolling_resistance");
  s.effects.rolling_damping = m.Bool("effects.rolling_damping");
  s.effects.gravity = m.Bool("effects.gravity");
  if (s.effects.rolling_damping && !s.effects.rolling_resistance) {
    throw InputError(m.At("effects.rolling_damping").where, "effects.rolling_damping", "true",
                     "the rolling dashpot belongs to the rolling spring: needs effects.rolling_resistance = true");
  }
  CheckGates(m, s.effects, source);

  m.CheckRequired(source);
  s.lx = m.At("box.lx").number;
  s.ly = m.At("box.ly").number;
  s.lz = m.At("box.lz").number;
  s.count = static_cast<int>(m.At("particles.count").integer);
  s.radii = m.At("particles.radii").list;
  s.mass_fractions = m.At("particles.mass_fractions").list;
  if (s.radii.size() != s.mass_fractions.size()) {
    throw InputError(m.At("particles.mass_fractions").where, "particles.mass_fractions",
                     m.At("particles.mass_fractions").written,
                     "needs one entry per radius (" + std::to_string(s.radii.size()) + " radii given)");
  }
  const double fsum = std::accumulate(s.mass_fractions.begin(), s.mass_fractions.end(), 0.0);
  if (std::abs(fsum - 1.0) > 1e-6) {
    throw InputError(m.At("particles.mass_fractions").where, "particles.mass_fractions",
                     m.At("particles.mass_fractions").written,
                     "must sum to 1 (they sum to " + FormatNumber(fsum) + ")");
  }

  s.material.youngs_modulus = m.At("material.youngs_modulus").number;
  s.material.poisson_ratio = m.At("material.poisson_ratio").number;
  s.material.density = m.At("material.density").number;
  if (s.effects.normal_damping) {
    Require(m, "material.restitution", source, " when effects.normal_damping = true");
    s.material.restitution = m.At("material.restitution").number;
  }
  if (s.effects.tangential_friction) {
    Require(m, "material.friction", source, " when effects.tangential_friction = true");
    s.material.friction = m.At("material.friction").number;
  }
  if (s.effects.rolling_resistance) {
    Require(m, "material.rolling_friction", source, " when effects.rolling_resistance = true");
    s.material.rolling_friction = m.At("material.rolling_friction").number;
  }
  if (s.effects.rolling_damping) {
    Require(m, "material.rolling_damping", source, " when effects.rolling_damping = true");
    s.material.rolling_damping = m.At("material.rolling_damping").number;
  }
  if (s.effects.gravity && m.Has("gravity.acceleration")) {
    const auto& g = m.At("gravity.acceleration");
    if (g.list.size() != 3) {
      throw InputError(g.where, "gravity.acceleration", g.written, "needs three components [gx, gy, gz]");
    }
    s.gravity = Eigen::Vector3d(g.list[0], g.list[1], g.list[2]);
  }

  // plates
  s.roughness = m.Text("plates.roughness") == "flat" ? Roughness::kFlat
                                                                                      : Roughness::kSawtooth;
  if (s.roughness == Roughness::kFlat) {
    for (const char* k : {"plates.tooth_width", "plates.tooth_height"}) {
      if (m.Has(k)) {
        throw InputError(m.At(k).where, k, m.At(k).written, "only for plates.roughness = \"sawtooth\"");
      }
    }
  } else {
    const double dmax = 2.0 * s.r_max();
    const double n_default = std::max(1.0, std::round(s.lx / (1.5 * dmax)));
    s.tooth_width = m.NumberOr("plates.tooth_width", s.lx / n_default);
    const double n_teeth = s.lx / s.tooth_width;
    if (std::abs(n_teeth - std::round(n_teeth)) > 1e-6 * n_teeth || std::round(n_teeth) < 1) {
      throw InputError(m.At("plates.tooth_width").where, "plates.tooth_width", m.At("plates.tooth_width").written,
                       "the teeth must tile box.lx = " + FormatNumber(s.lx) + " m: allowed lx / n, e.g. " +
                           FormatNumber(s.lx / std::max(1.0, std::round(n_teeth))) + " m");
    }
    s.tooth_height = m.NumberOr("plates.tooth_height", s.tooth_width * std::sqrt(3.0) / 2.0);
    if (s.tooth_height > 0.5 * s.ly) {
      throw InputError(m.Has("plates.tooth_height") ? m.At("plates.tooth_height").where : source,
                       "plates.tooth_height", FormatNumber(s.tooth_height),
                       "allowed: at most half of box.ly (" + FormatNumber(0.5 * s.ly) + " m)");
    }
  }

  // Servo defaults: the LIGGGHTS shear-cell input (0.05 m/s at 100 % error, cap 0.5 m/s for Y = 70 GPa,
  // rho = 2e6), scaled with the elastic wave speed sqrt(Y / rho) so that density-scaled scenes keep the
  // same servo response per time step.
  const double wave_speed = std::sqrt(s.material.youngs_modulus / s.material.density);
  s.servo_gain = m.NumberOr("servo.gain", 2.67e-4 * wave_speed);
  s.servo_max_velocity = m.NumberOr("servo.max_velocity", 2.67e-3 * wave_speed);

  // time step
  const bool has_dt = m.Has("time.dt"), has_frac = m.Has("time.dt_rayleigh_fraction");
  if (has_dt == has_frac) {
    throw InputError(source, "time.dt", has_dt ? m.At("time.dt").written : "(missing)",
                     "give exactly one of time.dt (s) and time.dt_rayleigh_fraction");
  }
  const double dt_r = RayleighTimeStep(s.r_min(), s.material);
  s.dt = has_dt ? m.At("time.dt").number : m.At("time.dt_rayleigh_fraction").number * dt_r;
  s.dt_rayleigh_fraction = s.dt / dt_r;
  s.allow_unstable = m.Bool("time.allow_unstable");
  const std::string dashpot = m.Text("time.rolling_dashpot");
  s.rolling_dashpot_scheme = dashpot == "stable"     ? RollingDashpotScheme::kStable
                             : dashpot == "implicit" ? RollingDashpotScheme::kImplicit
                                                     : RollingDashpotScheme::kExplicit;
  s.rotation_scheme = m.Text("time.rotation") == "stable" ? RotationScheme::kStable
                                                                                     : RotationScheme::kExplicit;
  s.translation_scheme = m.Text("time.translation") == "stable"
                             ? TranslationScheme::kStable
                             : TranslationScheme::kExplicit;
  if (s.translation_scheme == TranslationScheme::kStable && s.rotation_scheme != RotationScheme::kStable) {
    // the stable-rotation kernels sum the translational stiffness too (dem/force_kernel_impl.h)
    throw InputError(m.At("time.translation").where, "time.translation", m.At("time.translation").written,
                     "\"stable\" needs time.rotation = \"stable\" (set it too, or time.translation = \"explicit\")");
  }
  if (s.dt_rayleigh_fraction > kRayleighHardLimit && !s.allow_unstable) {
    const char* key = has_dt ? "time.dt" : "time.dt_rayleigh_fraction";
    throw InputError(m.At(key).where, key, m.At(key).written,
                     "the step is " + FormatNumber(s.dt_rayleigh_fraction) +
                         " of the Rayleigh step (" + FormatNumber(dt_r) + " s); allowed at most " +
                         FormatNumber(kRayleighHardLimit) + " of it (" + FormatNumber(kRayleighHardLimit * dt_r) +
                         " s), or set time.allow_unstable = true");
  }

  s.servo_integral_time = m.NumberOr("servo.integral_time", 5000.0 * s.dt);
  s.skin = m.NumberOr("neighbor.skin", 0.25 * s.r_min());
  s.guards.max_energy_drift = m.NumberOr("guards.max_energy_drift", s.guards.max_energy_drift);
  s.guards.max_spin_ratio = m.NumberOr("guards.max_spin_ratio", s.guards.max_spin_ratio);
  s.guards.stop_on_guard = m.Bool("guards.stop_on_guard");
  s.timeseries_strain = m.Number("output.timeseries_strain");
  s.compress_output_steps = m.Integer("output.compress_every_steps");
  s.output_hdf5 = m.Bool("output.hdf5");
  s.snapshot_strain = m.Number("output.snapshot_strain");
  if (!s.output_hdf5 && m.Has("output.snapshot_strain") && s.snapshot_strain > 0.0) {
    throw InputError(m.At("output.snapshot_strain").where, "output.snapshot_strain",
                     m.At("output.snapshot_strain").written, "snapshots go to run.h5: needs output.hdf5 = true");
  }
  if (!s.output_hdf5) s.snapshot_strain = 0.0;
  s.output_vtk = m.Bool("output.vtk");
  if (!s.output_vtk && m.Has("output.vtk_strain")) {
    throw InputError(m.At("output.vtk_strain").where, "output.vtk_strain", m.At("output.vtk_strain").written,
                     "VTK spacing needs output.vtk = true");
  }
  s.vtk_strain = s.output_vtk ? m.NumberOr("output.vtk_strain", s.snapshot_strain > 0.0 ? s.snapshot_strain : 0.05) : 0.0;
  if (!s.output_vtk && m.Has("output.vtk_data_mode")) {
    throw InputError(m.At("output.vtk_data_mode").where, "output.vtk_data_mode", m.At("output.vtk_data_mode").written,
                     "the VTK data mode needs output.vtk = true");
  }
  s.vtk_data_mode = m.Text("output.vtk_data_mode") == "appended" ? VtkDataMode::kAppended : VtkDataMode::kBinary;
  s.restart_every_steps = m.Integer("output.restart_every_steps");
  s.progress_seconds = m.Number("output.progress_seconds");

  // geometry checks that need the grains
  const double cutoff = 2.0 * s.r_max() + s.skin;
  for (auto [key, len] : {std::pair<const char*, double>{"box.lx", s.lx}, {"box.lz", s.lz}}) {
    if (len < 3.0 * cutoff) {
      throw InputError(m.At(key).where, key, m.At(key).written,
                       "too small for the grains: the periodic cell needs at least 3 neighbour cells, "
                       "allowed >= " + FormatNumber(3.0 * cutoff) + " m (3 * (2 r_max + skin))");
    }
  }
  if (s.ly < 4.0 * s.r_max()) {
    throw InputError(m.At("box.ly").where, "box.ly", m.At("box.ly").written,
                     "too small for the grains: allowed >= " + FormatNumber(4.0 * s.r_max()) + " m");
  }
  const double solid = SolidVolume(s);
  const double free_volume = s.lx * s.lz * (s.ly - 2.0 * s.r_max());
  const double fill = solid / free_volume;
  if (fill > kMaxInsertionFraction) {
    throw InputError(m.At("particles.count").where, "particles.count", m.At("particles.count").written,
                     "more grains than fit: they would fill " + FormatNumber(fill) +
                         " of the insertion gap; random insertion allows at most " +
                         FormatNumber(kMaxInsertionFraction) + " (at most about " +
                         std::to_string(static_cast<long>(s.count * kMaxInsertionFraction / fill)) +
                         " grains, or a larger box.ly)");
  }

  // stages
  if (stages == nullptr || stages->as_array().empty()) {
    throw InputError(source, "stages", "(missing)", "at least one [[stages]] entry (compress first)");
  }
  if (stages->as_array().size() > kMaxSceneStages) {
    throw InputError(WhereInToml(source, *stages), "stages", std::to_string(stages->as_array().size()) + " entries",
                     "at most " + std::to_string(kMaxSceneStages) + " [[stages]] entries (the limit of a scene)");
  }
  double previous_stress = 0.0;
  std::size_t k = 0;
  for (const auto& e : stages->as_array()) {
    StageSpec st = ReadStage(e, k++, source, previous_stress, s.dt);
    previous_stress = st.normal_stress;
    s.stages.push_back(st);
  }
  // default settle speed of a compress stage: the rms grain speed whose kinetic stress rho v^2 is
  // 1e-4 of the target stress. Elastic grains (e = 1) rattle for a long time after compaction; below
  // this the rattling carries a negligible share of the stress.
  for (auto& st : s.stages) {
    if (st.type == StageSpec::Type::kCompress && st.settle_velocity <= 0.0) {
      st.settle_velocity = 1e-2 * std::sqrt(st.normal_stress / s.material.density);
    }
  }
  CheckDerivedNumbers(s);
  return s;
}

Scene ParseSceneFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "", "", "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "", "is a folder, not a scene file");
  return ParseSceneText(ReadBoundedFile(path, kMaxTomlBytes, "a readable scene file (TOML)"), path);
}

const char* RollingDashpotSchemeName(RollingDashpotScheme scheme) {
  switch (scheme) {
    case RollingDashpotScheme::kStable:
      return "stable";
    case RollingDashpotScheme::kImplicit:
      return "implicit";
    case RollingDashpotScheme::kExplicit:
      break;
  }
  return "explicit";
}

std::string ResolvedSceneToml(const Scene& s) {
  std::ostringstream o;
  o.imbue(std::locale(o.getloc(), new ExactDoublePut));
  auto b = [](bool v) { return v ? "true" : "false"; };
  auto list = [&](const std::vector<double>& v) {
    std::ostringstream l;
    l.imbue(std::locale(o.getloc(), new ExactDoublePut));
    l << "[";
    for (std::size_t i = 0; i < v.size(); ++i) l << (i ? ", " : "") << v[i];
    l << "]";
    return l.str();
  };
  o << "# resolved scene: every default filled in, SI units (unit in the comment)\n";
  o << "# source: " << s.source << "\n\n";
  o << "[scene]\nname = \"" << s.name << "\"\nseed = " << s.seed << "\n\n";
  o << "[effects]\nnormal_damping = " << b(s.effects.normal_damping)
    << "\ntangential_friction = " << b(s.effects.tangential_friction)
    << "\nrolling_resistance = " << b(s.effects.rolling_resistance)
    << "\nrolling_damping = " << b(s.effects.rolling_damping) << "\ngravity = " << b(s.effects.gravity) << "\n\n";
  o << "[box]\nlx = " << s.lx << "  # m\nly = " << s.ly << "  # m\nlz = " << s.lz << "  # m\n\n";
  o << "[particles]\ncount = " << s.count << "\nradii = " << list(s.radii)
    << "  # m\nmass_fractions = " << list(s.mass_fractions) << "\n\n";
  o << "[material]\nyoungs_modulus = " << s.material.youngs_modulus << "  # Pa\npoisson_ratio = "
    << s.material.poisson_ratio << "\ndensity = " << s.material.density << "  # kg/m^3\n";
  if (s.effects.normal_damping) o << "restitution = " << s.material.restitution << "\n";
  if (s.effects.tangential_friction) o << "friction = " << s.material.friction << "\n";
  if (s.effects.rolling_resistance) o << "rolling_friction = " << s.material.rolling_friction << "\n";
  if (s.effects.rolling_damping) o << "rolling_damping = " << s.material.rolling_damping << "\n";
  o << "\n";
  if (s.effects.gravity) {
    o << "[gravity]\nacceleration = [" << s.gravity.x() << ", " << s.gravity.y() << ", " << s.gravity.z()
      << "]  # m/s^2\n\n";
  }
  o << "[plates]\nroughness = \"" << (s.roughness == Roughness::kFlat ? "flat" : "sawtooth") << "\"\n";
  if (s.roughness == Roughness::kSawtooth) {
    o << "tooth_width = " << s.tooth_width << "  # m\ntooth_height = " << s.tooth_height << "  # m\n";
  }
  o << "\n[servo]\ngain = " << s.servo_gain << "  # m/s\nmax_velocity = " << s.servo_max_velocity
    << "  # m/s\nintegral_time = " << s.servo_integral_time << "  # s\n\n";
  o << "[time]\ndt = " << s.dt << "  # s (" << s.dt_rayleigh_fraction << " of the Rayleigh step)\n"
    << "allow_unstable = " << b(s.allow_unstable) << "\n";
  if (s.effects.rolling_damping) {
    o << "rolling_dashpot = \"" << RollingDashpotSchemeName(s.rolling_dashpot_scheme) << "\"\n";
  }
  if (s.effects.tangential_friction) {
    o << "rotation = \"" << (s.rotation_scheme == RotationScheme::kStable ? "stable" : "explicit") << "\"\n";
    o << "translation = \"" << (s.translation_scheme == TranslationScheme::kStable ? "stable" : "explicit") << "\"\n";
  }
  o << "\n";
  o << "[neighbor]\nskin = " << s.skin << "  # m\n\n";
  o << "[guards]\nmax_energy_drift = " << s.guards.max_energy_drift << "\nmax_spin_ratio = " << s.guards.max_spin_ratio
    << "\nstop_on_guard = " << b(s.guards.stop_on_guard) << "\n\n";
  o << "[output]\ntimeseries_strain = " << s.timeseries_strain << "\nhdf5 = " << b(s.output_hdf5)
    << "\nsnapshot_strain = " << s.snapshot_strain << "\nvtk = " << b(s.output_vtk);
  if (s.output_vtk) {
    o << "\nvtk_strain = " << s.vtk_strain
      << "\nvtk_data_mode = \"" << (s.vtk_data_mode == VtkDataMode::kAppended ? "appended" : "binary") << "\"";
  }
  o << "\ncompress_every_steps = "
    << s.compress_output_steps << "\nrestart_every_steps = " << s.restart_every_steps
    << "\nprogress_seconds = " << s.progress_seconds << "  # s\n";
  for (const auto& st : s.stages) {
    o << "\n[[stages]]\n";
    if (st.type == StageSpec::Type::kCompress) {
      o << "type = \"compress\"\nnormal_stress = " << st.normal_stress << "  # Pa\ntolerance = " << st.tolerance
        << "\nsettle_velocity = " << st.settle_velocity << "  # m/s\nmax_time = " << st.max_time << "  # s\n";
    } else {
      o << "type = \"shear\"\nnormal_stress = " << st.normal_stress << "  # Pa\nvelocity = " << st.velocity
        << "  # m/s\nstrain = " << st.strain << "\n";
    }
  }
  return o.str();
}

}  // namespace gouge::dem
