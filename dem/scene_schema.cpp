#include "dem/scene_schema.h"

#include <limits>

namespace gouge::dem {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr bool kOpen = true;
constexpr bool kClosed = false;

using K = KeyKind;

// Row: path, kind, unit, min, max, min open, max open, choices, default, the effect (scene keys) or stage
// type (stage keys) the key needs, help.
// The order of rows is the order of the resolved scene file.
constexpr KeyDecl kSceneKeys[] = {
    {"scene.name", K::kString, "", 0, 0, kClosed, kClosed, "", "", "", "a name for the run"},
    {"scene.seed", K::kInteger, "", 0, 9.0e15, kClosed, kClosed, "", "1", "",
     "random seed of the grain insertion (same seed, same packing)"},

    {"effects.normal_damping", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "",
     "viscous normal/tangential damping from material.restitution (off = elastic, e = 1)"},
    {"effects.tangential_friction", K::kBool, "", 0, 0, kClosed, kClosed, "", "true", "",
     "Mindlin tangential spring with Coulomb cap material.friction"},
    {"effects.rolling_resistance", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "",
     "elastic-plastic rolling spring (EPSD) with cap material.rolling_friction"},
    {"effects.rolling_damping", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "",
     "rolling viscous dashpot material.rolling_damping, switched off at the plastic cap"},
    {"effects.gravity", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "", "body force gravity.acceleration"},

    {"box.lx", K::kDouble, "m", 0, kInf, kOpen, kOpen, "", kRequired, "", "periodic length along the shear direction x"},
    {"box.ly", K::kDouble, "m", 0, kInf, kOpen, kOpen, "", kRequired, "",
     "initial free gap between the two plates' tooth tips, where grains are inserted"},
    {"box.lz", K::kDouble, "m", 0, kInf, kOpen, kOpen, "", kRequired, "", "periodic length along z"},

    {"particles.count", K::kInteger, "", 1, 1.0e8, kClosed, kClosed, "", kRequired, "", "number of grains"},
    {"particles.radii", K::kDoubleList, "m", 0, kInf, kOpen, kOpen, "", kRequired, "", "radius of each size class"},
    {"particles.mass_fractions", K::kDoubleList, "", 0, 1, kOpen, kClosed, "", kRequired, "",
     "mass fraction of each size class (sum 1)"},

    {"material.youngs_modulus", K::kDouble, "Pa", 0, kInf, kOpen, kOpen, "", kRequired, "", "Young's modulus Y"},
    {"material.poisson_ratio", K::kDouble, "", 0, 0.5, kClosed, kOpen, "", kRequired, "", "Poisson ratio nu"},
    {"material.density", K::kDouble, "kg/m^3", 0, kInf, kOpen, kOpen, "", kRequired, "",
     "grain density rho (density scaling: give the scaled value)"},
    {"material.restitution", K::kDouble, "", 0, 1, kOpen, kOpen, "", "", "normal_damping",
     "coefficient of restitution e"},
    {"material.friction", K::kDouble, "", 0, 10, kOpen, kClosed, "", "", "tangential_friction",
     "particle friction coefficient mu_p"},
    {"material.rolling_friction", K::kDouble, "", 0, 10, kOpen, kClosed, "", "", "rolling_resistance",
     "rolling friction coefficient mu_r"},
    {"material.rolling_damping", K::kDouble, "", 0, 100, kOpen, kClosed, "", "", "rolling_damping",
     "rolling viscous damping ratio eta_r"},

    {"gravity.acceleration", K::kDoubleList, "m/s^2", -1.0e6, 1.0e6, kClosed, kClosed, "", "", "gravity",
     "gravitational acceleration vector [gx, gy, gz]"},

    {"plates.roughness", K::kString, "", 0, 0, kClosed, kClosed, "sawtooth|flat", "sawtooth", "",
     "plate surface: sawtooth ridges along z, or flat"},
    {"plates.tooth_width", K::kDouble, "m", 0, kInf, kOpen, kOpen, "", "", "",
     "sawtooth period along x (must tile box.lx); default lx / round(lx / (1.5 d_max))"},
    {"plates.tooth_height", K::kDouble, "m", 0, kInf, kOpen, kOpen, "", "", "",
     "sawtooth height; default that of an equilateral tooth, width * sqrt(3) / 2"},

    {"servo.gain", K::kDouble, "m/s", 0, kInf, kOpen, kOpen, "", "", "",
     "top-plate speed at 100 % normal-stress error (speed = gain * error, capped); default 2.67e-4 sqrt(Y / rho)"},
    {"servo.max_velocity", K::kDouble, "m/s", 0, kInf, kOpen, kOpen, "", "", "",
     "hard cap on the top-plate speed; default 2.67e-3 sqrt(Y / rho)"},

    {"servo.integral_time", K::kDouble, "s", 0, kInf, kClosed, kOpen, "", "", "",
     "integral time of the PI servo (removes the stress lag while the layer dilates); 0 = off; "
     "default 5000 time steps"},

    {"time.dt", K::kDouble, "s", 0, kInf, kOpen, kOpen, "", "", "", "time step (or give time.dt_rayleigh_fraction)"},
    {"time.dt_rayleigh_fraction", K::kDouble, "", 0, 10, kOpen, kClosed, "", "", "",
     "time step as a fraction of the Rayleigh step of the smallest grain"},
    {"time.allow_unstable", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "",
     "run even if the time step exceeds a hard stability bound (flagged, not refused)"},
    {"time.rolling_dashpot", K::kString, "", 0, 0, kClosed, kClosed, "explicit|stable|implicit", "explicit",
     "rolling_damping",
     "rolling-dashpot update: explicit (the paper's and LIGGGHTS' -C_r w_r; has a step limit), stable "
     "(coefficient limited by each grain's spin-inertia share: no step limit, but less damping than C_r at "
     "large steps) or implicit (-C_r w_r at the end-of-step spins, solved over the contact network each step: "
     "no step limit, the full C_r)"},
    {"time.rotation", K::kString, "", 0, 0, kClosed, kClosed, "explicit|stable", "explicit", "tangential_friction",
     "spin update: explicit (the paper's and LIGGGHTS' w += dt/2 T / I; the tangential-spring spin mode limits "
     "the step) or stable (each grain's spin inertia raised, for the velocity update only, by 2 dt^2 times the "
     "rotational stiffness of its contacts: no spin-mode step limit)"},
    {"time.translation", K::kString, "", 0, 0, kClosed, kClosed, "explicit|stable", "explicit", "tangential_friction",
     "velocity update: explicit (the paper's v += dt/2 F / m; the translational contact modes limit the step) or "
     "stable (each grain's mass raised, for the velocity update only, by dt^2 times the translational stiffness "
     "of its contacts: per-grain density scaling, no step limit; needs time.rotation = \"stable\")"},

    {"guards.max_energy_drift", K::kDouble, "", 0, kInf, kOpen, kOpen, "", "", "",
     "flag a time-series row when |energy_residual_rel| exceeds this (watchdog bit 1); default 0.05"},
    {"guards.max_spin_ratio", K::kDouble, "", 0, kInf, kOpen, kOpen, "", "", "",
     "flag a row when spin_ratio = omega_rms r50 / max(v_rms, shear rate r50) exceeds this (watchdog bit 2); "
     "default 10"},
    {"guards.stop_on_guard", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "",
     "true: a flagged row writes restart/latest.restart and stops the run with what to change; false: "
     "flagged, not stopped (a non-finite state always stops)"},

    {"neighbor.skin", K::kDouble, "m", 0, kInf, kOpen, kOpen, "", "", "",
     "Verlet skin; default 0.25 r_min (the list is rebuilt once two grains that may meet, or a grain and "
     "the top plate, have together moved it since the last build)"},

    {"output.timeseries_strain", K::kDouble, "", 0, 1, kOpen, kClosed, "", "0.002", "",
     "time-series spacing in shear stages, in shear strain"},
    {"output.hdf5", K::kBool, "", 0, 0, kClosed, kClosed, "", "true", "",
     "write run.h5: the time series and the snapshots (grains and contacts) that homogenize reads"},
    {"output.snapshot_strain", K::kDouble, "", 0, 1000, kClosed, kClosed, "", "0.05", "",
     "snapshot spacing in shear stages, in shear strain (0: none; one more at the end of each compress stage)"},
    {"output.vtk", K::kBool, "", 0, 0, kClosed, kClosed, "", "false", "",
     "write vtk/: particles, contacts and plates (VTK XML, binary, zlib) and .pvd collections for ParaView"},
    {"output.vtk_strain", K::kDouble, "", 0, 1000, kOpen, kClosed, "", "", "",
     "VTK spacing in shear stages, in shear strain (one more at the end of each compress stage); "
     "default output.snapshot_strain, or 0.05; needs output.vtk = true"},
    {"output.vtk_data_mode", K::kString, "", 0, 0, kClosed, kClosed, "binary|appended", "binary", "",
     "layout of the VTK files: binary (arrays inline, base64, zlib; read by every ParaView, Debian 12's 5.11 "
     "included) or appended (raw arrays after the XML, zlib: a quarter smaller, as fast to write; only for "
     "a ParaView that parses it: Debian 12's 5.11 does not, nor a VTK 9.1 or 9.2 on an updated expat); "
     "needs output.vtk = true"},
    {"output.compress_every_steps", K::kInteger, "", 1, 1.0e12, kClosed, kClosed, "", "1000", "",
     "time-series spacing in compress stages, in steps"},
    {"output.restart_every_steps", K::kInteger, "", 0, 1.0e15, kClosed, kClosed, "", "0", "",
     "restart-file period in steps (0: only at stage ends)"},
    {"output.progress_seconds", K::kDouble, "s", 0, 1.0e6, kOpen, kClosed, "", "5", "",
     "wall time between progress lines"},
};

constexpr KeyDecl kStageKeys[] = {
    {"stages.type", K::kString, "", 0, 0, kClosed, kClosed, "compress|shear", kRequired, "",
     "compress: servo the top plate to normal_stress; shear: drive the bottom plate"},
    {"stages.normal_stress", K::kDouble, "Pa", 0, kInf, kOpen, kOpen, "", "", "",
     "normal stress held by the top plate (shear stages default to the previous stage's)"},
    {"stages.velocity", K::kDouble, "m/s", 0, kInf, kOpen, kOpen, "", "", "shear",
     "bottom-plate velocity along +x"},
    {"stages.strain", K::kDouble, "", 0, 1000, kOpen, kClosed, "", "", "shear",
     "shear strain (bottom-plate displacement / layer height) to reach"},
    {"stages.tolerance", K::kDouble, "", 0, 0.5, kOpen, kClosed, "", "0.01", "compress",
     "relative normal-stress error that counts as reached"},
    {"stages.settle_velocity", K::kDouble, "m/s", 0, kInf, kOpen, kOpen, "", "", "compress",
     "rms grain speed below which the packing counts as settled; default 0.01 sqrt(P / rho)"},
    {"stages.max_time", K::kDouble, "s", 0, kInf, kOpen, kOpen, "", "", "compress",
     "physical time after which settling stops with a warning"},
};

}  // namespace

std::span<const KeyDecl> SceneKeys() { return kSceneKeys; }
std::span<const KeyDecl> StageKeys() { return kStageKeys; }

}  // namespace gouge::dem
