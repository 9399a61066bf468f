// The scene: everything a run needs, resolved (every default filled in), in SI units.
// Parsed from TOML by ParseSceneFile (scene.cpp) against the key table of scene_schema.cpp.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace gouge::dem {

/// The effects a scene enables; the contact kernel is built from exactly these (kernel_registry.cpp).
struct Effects {
  bool normal_damping = false;       ///< viscous normal and tangential damping from the restitution e
  bool tangential_friction = true;   ///< Mindlin spring with Coulomb cap
  bool rolling_resistance = false;   ///< elastic-plastic rolling spring (EPSD)
  bool rolling_damping = false;      ///< rolling viscous dashpot, off at the plastic cap (EPSD)
  bool gravity = false;              ///< body force m g
};

enum class Roughness { kSawtooth, kFlat };

/// How the VTK files of vtk/ hold their arrays (output.vtk_data_mode): binary = inline, base64-encoded
/// in each DataArray element, zlib-compressed; appended = raw bytes after the XML, zlib-compressed
/// (smaller and faster to write, but Debian 12's ParaView 5.11 with its current expat cannot parse it).
enum class VtkDataMode { kBinary, kAppended };

/// How the rolling dashpot is integrated (time.rolling_dashpot; dem/contact/rolling.h,
/// docs/theory/time-integration.md, "The stable rolling dashpot"):
/// explicit = the paper's and LIGGGHTS' -C_r w_r, stable = the inertia-limited exponential coefficient,
/// implicit = -C_r w_r at the end-of-step spins, solved over the contact network ("The implicit rolling dashpot").
enum class RollingDashpotScheme { kExplicit, kStable, kImplicit };

/// The scene key's word for a scheme: "explicit", "stable" or "implicit".
const char* RollingDashpotSchemeName(RollingDashpotScheme scheme);

/// How the spins are advanced (time.rotation; dem/spin_inertia.h, docs/theory/time-integration.md,
/// "The stable rotation"): explicit = the
/// paper's and LIGGGHTS' w += dt/2 T / I; stable = each grain's spin inertia augmented, for the velocity
/// update only, by dt^2 / c times the rotational stiffness of its contacts (no spin-mode step limit).
enum class RotationScheme { kExplicit, kStable };

/// How the velocities are advanced (time.translation; dem/spin_inertia.h, docs/theory/time-integration.md,
/// "The stable translation"): explicit =
/// v += dt/2 F / m; stable = each grain's mass augmented, for the velocity update only, by dt^2 / c_t times
/// the translational stiffness of its contacts (per-grain density scaling; needs the stable rotation).
enum class TranslationScheme { kExplicit, kStable };

struct Material {
  double youngs_modulus = 0.0;  ///< Y, Pa
  double poisson_ratio = 0.0;   ///< nu
  double density = 0.0;         ///< rho, kg/m^3
  double restitution = 1.0;     ///< e (only with normal_damping)
  double friction = 0.0;        ///< mu_p (only with tangential_friction)
  double rolling_friction = 0.0;  ///< mu_r (only with rolling_resistance)
  double rolling_damping = 0.0;   ///< eta_r (only with rolling_damping)
};

/// The run's watchdog (dem/run.cpp; docs/theory/time-integration.md, "The watchdog"): thresholds that flag a row of the time series
/// (column `watchdog`) and the log; a non-finite state always stops the run.
struct Guards {
  double max_energy_drift = 0.05;  ///< |energy_residual_rel| above this flags bit 1
  double max_spin_ratio = 10.0;    ///< spin_ratio above this flags bit 2
  bool stop_on_guard = false;      ///< true: a flagged row writes restart/latest.restart and stops the run
};

struct StageSpec {
  enum class Type { kCompress, kShear };
  Type type = Type::kCompress;
  double normal_stress = 0.0;     ///< target normal stress held by the servo, Pa
  double velocity = 0.0;          ///< bottom-plate velocity in +x (shear), m/s
  double strain = 0.0;            ///< shear strain to reach in this stage (shear)
  double tolerance = 0.01;        ///< compress: relative stress error that counts as reached
  double settle_velocity = 0.0;   ///< compress: rms grain speed that counts as settled, m/s
  double max_time = 0.0;          ///< compress: give up settling after this physical time, s
};

struct Scene {
  std::string source;   ///< the file it came from
  std::string name;
  std::uint64_t seed = 1;
  Effects effects;

  // box: x shear direction (periodic), y across the layer, z periodic
  double lx = 0.0, ly = 0.0, lz = 0.0;  ///< m; ly is the initial free gap between the plates' tooth tips

  int count = 0;                      ///< number of grains
  std::vector<double> radii;          ///< m, one per size class
  std::vector<double> mass_fractions; ///< one per size class, sum 1

  Material material;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, -9.81, 0.0);  ///< m/s^2 (only with effects.gravity)

  Roughness roughness = Roughness::kSawtooth;
  double tooth_width = 0.0;   ///< m, tiles lx
  double tooth_height = 0.0;  ///< m

  double servo_gain = 0.0;          ///< plate speed at 100 % stress error, m/s
  double servo_max_velocity = 0.0;  ///< hard cap on the plate speed, m/s
  double servo_integral_time = 0.0;  ///< integral time of the PI servo, s (0: proportional only)

  double dt = 0.0;                  ///< time step, s (resolved from dt or dt_rayleigh_fraction)
  double dt_rayleigh_fraction = 0.0;  ///< dt / Rayleigh step (resolved either way)
  bool allow_unstable = false;      ///< run even when dt violates a hard bound
  RollingDashpotScheme rolling_dashpot_scheme = RollingDashpotScheme::kExplicit;
  RotationScheme rotation_scheme = RotationScheme::kExplicit;
  TranslationScheme translation_scheme = TranslationScheme::kExplicit;

  double skin = 0.0;  ///< Verlet skin, m

  Guards guards;

  std::vector<StageSpec> stages;

  double timeseries_strain = 0.0;       ///< output spacing in shear stages (strain)
  bool output_hdf5 = true;              ///< write run.h5 (time series and snapshots)
  double snapshot_strain = 0.0;         ///< snapshot spacing in shear stages (strain); 0: none
  bool output_vtk = false;              ///< write vtk/ (particles, contacts, plates, .pvd)
  double vtk_strain = 0.0;              ///< VTK spacing in shear stages (strain), when output_vtk
  VtkDataMode vtk_data_mode = VtkDataMode::kBinary;  ///< layout of the VTK files, when output_vtk
  std::int64_t compress_output_steps = 0;  ///< output spacing in compress stages (steps)
  std::int64_t restart_every_steps = 0;    ///< 0: restart files at stage ends only
  double progress_seconds = 0.0;           ///< wall time between progress lines

  // derived
  double r_max() const;
  double r_min() const;
  double d50() const;  ///< median diameter by mass, m
};

/// Reads, validates and resolves a scene file. Throws gouge::InputError naming file, key, value and
/// the allowed range for any problem; nothing is written.
Scene ParseSceneFile(const std::string& path);

/// Same, from TOML text (source names it in messages).
Scene ParseSceneText(const std::string& text, const std::string& source);

/// The resolved scene as TOML with every default filled in and the unit of each value as a comment.
std::string ResolvedSceneToml(const Scene& scene);

/// Numbers of grains per size class from the mass fractions (rounded, summing to count).
std::vector<int> GrainsPerClass(const Scene& scene);
/// Total volume of the grains (GrainsPerClass of each radius), m^3.
double SolidVolume(const Scene& scene);
/// Height of the layer when packed at kPackedSolidFraction (common/constants.h), m: the estimate of
/// step counts and inertial numbers before a run.
double PackedHeight(const Scene& scene);

}  // namespace gouge::dem
