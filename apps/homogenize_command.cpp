// `gouge homogenize RUN_DIR... [--stage K]`: continuum profiles, steady-state statistics, dissipation
// split, band thickness, balance checks and params.json from run folders (docs/theory/homogenization.md).
// Wiring only: it reads what `gouge run` wrote (scene.toml, timeseries.csv, snapshots/) with dem/'s
// readers and hands plain data to homogenize/ (docs/theory/homogenization.md). Exit codes: 0 all checks passed,
// 1 a consistency check failed (outputs are still written, the summary names the failure), 2 bad input.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "dem/run_identity.h"
#include "dem/scene.h"
#include "dem/time_step.h"
#include "common/input_error.h"
#include "dem/writers/run_h5.h"
#include "dem/writers/run_integrity.h"
#include "dem/writers/timeseries_reader.h"
#include "homogenize/affine_moduli.h"
#include "homogenize/balance_checks.h"
#include "homogenize/dissipation.h"
#include "homogenize/mu_of_i_fit.h"
#include "homogenize/parameter_export.h"
#include "homogenize/profile_output.h"
#include "homogenize/profile_vtr.h"
#include "homogenize/profiles.h"
#include "homogenize/run_measures.h"
#include "homogenize/stage_summary.h"
#include "homogenize/steady_state.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;
namespace hz = gouge::homogenize;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Options {
  std::vector<std::string> run_dirs;
  int stage = -1;
  std::string kernel = "gaussian";
  double width = 0.0;        // m, 0: 0.5 d50
  double band_window = 0.05; // strain
  std::string params_path;
  bool quiet = false;
};

// What one run folder holds, read once.
struct RunData {
  std::string dir;
  dem::Scene scene;
  dem::TimeseriesTable ts;
  std::map<int, std::vector<dem::Snapshot>> snapshots;  // by stage, in strain order
};

// One stage's analysis, kept for the ensemble and the final lines.
struct StageResult {
  int stage = 0;
  hz::StageSummary summary;
  nlohmann::json checks;  // machine-readable check results (homogenize_checks.json)
  std::string extra;   // lines the summary adds (profiles, whole-stage balance)
  std::string moduli;  // G, K, K0 lines (the same for every stage of a run)
};

std::string Fmt(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

void Progress(const Options& o, const std::string& line, bool done) {
  if (o.quiet) return;
  static const bool tty = ::isatty(2) != 0;
  if (tty) {
    std::fprintf(stderr, "\r%s\033[K%s", line.c_str(), done ? "\n" : "");
  } else if (done) {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

std::string StageList(const dem::Scene& scene) {
  std::string s;
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    if (scene.stages[k].type != dem::StageSpec::Type::kShear) continue;
    s += (s.empty() ? "" : ", ") + std::to_string(k);
  }
  return s.empty() ? std::string("none (the scene has no shear stage)") : s;
}

RunData ReadRun(const std::string& dir, const Options& o, std::size_t run_index, std::size_t runs) {
  if (!fs::is_directory(dir)) {
    throw InputError("command line", "RUN_DIR", dir, "an existing run folder written by `gouge run --out`");
  }
  RunData r;
  r.dir = dir;
  const fs::path scene_file = fs::path(dir) / "scene.toml";
  if (!fs::exists(scene_file)) {
    throw InputError(scene_file.string(), "", "", "a run folder with scene.toml (written by `gouge run`)");
  }
  r.scene = dem::ParseSceneFile(scene_file.string());
  r.ts = dem::ReadTimeseries((fs::path(dir) / "timeseries.csv").string());
  const std::vector<std::string> names = dem::ListSnapshots(dir);
  if (names.empty()) {
    throw InputError((fs::path(dir) / "snapshots").string(), "", "",
                     "at least one snapshot (snapshots/NNNNNN.h5); run the scene with output.hdf5 = true and "
                     "output.snapshot_strain > 0");
  }
  // every snapshot must be this folder's own (run.id, scene.toml) and under the name it was written as
  const std::uint64_t run_id = dem::ReadRunIdFile(dir);
  std::uint64_t scene_hash = 0;
  {
    std::ifstream in(scene_file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    scene_hash = dem::HashText(text.str());
  }
  std::vector<std::int64_t> steps;
  for (std::size_t i = 0; i < names.size(); ++i) {
    dem::Snapshot s = dem::ReadSnapshot(dir, names[i]);
    dem::CheckSnapshotIdentity(dir, names[i], s, run_id, scene_hash);
    steps.push_back(s.step);
    if (s.stage < 0 || s.stage >= static_cast<int>(r.scene.stages.size())) {
      throw InputError((fs::path(dir) / "snapshots" / (names[i] + ".h5")).string(), "stage", std::to_string(s.stage),
                       "a stage index of the run's scene (0.." + std::to_string(r.scene.stages.size() - 1) + ")");
    }
    r.snapshots[s.stage].push_back(std::move(s));
    Progress(o,
             "homogenize: run " + std::to_string(run_index + 1) + "/" + std::to_string(runs) + ": snapshots read " +
                 std::to_string(i + 1) + "/" + std::to_string(names.size()),
             i + 1 == names.size());
  }
  // nothing is averaged over a folder that is not the run as it was written
  const std::string checked = dem::CheckRunIntegrity(dir, r.scene, r.ts, names, steps);
  Progress(o, "homogenize: " + dir + ": " + checked, true);
  for (auto& [k, v] : r.snapshots) {
    std::stable_sort(v.begin(), v.end(), [](const dem::Snapshot& a, const dem::Snapshot& b) { return a.strain < b.strain; });
  }
  return r;
}

// Rows of the time series that belong to stage k.
std::vector<std::size_t> StageRows(const dem::TimeseriesTable& ts, int k) {
  std::vector<std::size_t> rows;
  const auto& stage = ts.Column("stage");
  for (std::size_t i = 0; i < stage.size(); ++i) {
    if (static_cast<int>(std::lround(stage[i])) == k) rows.push_back(i);
  }
  return rows;
}

std::vector<double> Pick(const std::vector<double>& col, const std::vector<std::size_t>& rows) {
  std::vector<double> out;
  out.reserve(rows.size());
  for (std::size_t i : rows) out.push_back(col[i]);
  return out;
}

hz::EnergyRecord Record(const dem::TimeseriesTable& ts, std::size_t i) {
  hz::EnergyRecord e;
  e.strain = ts.Column("strain")[i];
  e.plate_work = ts.Column("plate_work")[i];
  e.kinetic = ts.Column("ke_translational")[i] + ts.Column("ke_rotational")[i];
  e.elastic = ts.Column("elastic_energy")[i];
  e.sliding = ts.Column("dissipated_sliding")[i];
  e.rolling_plastic = ts.Column("dissipated_rolling_plastic")[i];
  e.rolling_viscous = ts.Column("dissipated_rolling_viscous")[i];
  e.normal_viscous = ts.Column("dissipated_normal_viscous")[i];
  e.tangential_viscous = ts.Column("dissipated_tangential_viscous")[i];
  return e;
}

// The end-of-compaction snapshot before stage k (the last compress stage before it), if any.
const dem::Snapshot* CompactionSnapshot(const RunData& r, int k) {
  for (int j = k - 1; j >= 0; --j) {
    if (r.scene.stages[static_cast<std::size_t>(j)].type != dem::StageSpec::Type::kCompress) continue;
    const auto it = r.snapshots.find(j);
    if (it != r.snapshots.end() && !it->second.empty()) return &it->second.back();
    return nullptr;
  }
  return nullptr;
}

hz::Provenance Prov(const RunData& r, int stage, double begin, double end, const std::string& method) {
  hz::Provenance p;
  p.runs = {r.dir};
  p.stage = stage;
  p.strain_begin = begin;
  p.strain_end = end;
  p.seeds = {static_cast<int>(r.scene.seed)};
  p.method = method;
  return p;
}

StageResult AnalyzeStage(const RunData& r, int k, const Options& o) {
  const dem::StageSpec& spec = r.scene.stages[static_cast<std::size_t>(k)];
  const auto it = r.snapshots.find(k);
  if (it == r.snapshots.end() || it->second.size() < 2) {
    throw InputError((fs::path(r.dir) / "snapshots").string(), "stage " + std::to_string(k),
                     std::to_string(it == r.snapshots.end() ? 0 : it->second.size()) + " snapshots",
                     "at least 2 snapshots in the shear stage (lower output.snapshot_strain)");
  }
  const std::vector<dem::Snapshot>& snaps = it->second;
  const double area = r.scene.lx * r.scene.lz;

  hz::CgOptions cg;
  cg.kernel = hz::ParseKernel(o.kernel);
  cg.width = o.width;
  // One grid for the stage covering every snapshot's plates (the layer dilates while shearing).
  // y_b, y_t: stage means of the plate contact heights; the grid spans every grain of every snapshot.
  double y_b = 0.0, y_t = 0.0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : snaps) {
    const auto [b, t] = hz::PlateContactHeights(s);
    const auto [l, h] = hz::GrainExtent(s);
    y_b += b / static_cast<double>(snaps.size());
    y_t += t / static_cast<double>(snaps.size());
    lo = std::min(lo, l);
    hi = std::max(hi, h);
  }
  const hz::ProfileGrid grid = hz::MakeCoveringGrid(y_b, y_t, lo, hi, hz::ResolveWidth(snaps.front(), cg),
                                                    hz::ResolveCutoff(snaps.front(), cg));

  // Time series of the stage (docs/theory/homogenization.md#steady-state-and-uncertainty), at the scene's fixed strain spacing.
  const std::vector<std::size_t> rows = StageRows(r.ts, k);
  if (rows.size() < 10) {
    throw InputError((fs::path(r.dir) / "timeseries.csv").string(), "stage " + std::to_string(k),
                     std::to_string(rows.size()) + " rows", "at least 10 rows of the stage (an unfinished run?)");
  }
  std::vector<double> tau, sigma_n, mu;
  hz::PlateSeries(Pick(r.ts.Column("top_fx"), rows), Pick(r.ts.Column("bottom_fx"), rows),
                  Pick(r.ts.Column("top_fy"), rows), Pick(r.ts.Column("bottom_fy"), rows), area, &tau, &sigma_n, &mu);
  const std::vector<double> strain_raw = Pick(r.ts.Column("strain"), rows);
  const std::vector<double> height_raw = Pick(r.ts.Column("height"), rows);
  const double dgamma = r.scene.timeseries_strain;
  hz::StageInput in;
  in.run = r.dir;
  in.stage = k;
  in.seed = static_cast<int>(r.scene.seed);
  in.mu = hz::ResampleAtStrain(strain_raw, mu, dgamma, &in.strain);
  in.height = hz::ResampleAtStrain(strain_raw, height_raw, dgamma);
  if (r.ts.Has("watchdog")) {
    const std::vector<double> flags = Pick(r.ts.Column("watchdog"), rows);
    for (std::size_t i = 0; i < flags.size(); ++i) {
      if (flags[i] != 0.0) in.flagged_strains.push_back(strain_raw[i]);
    }
  }

  // Steady window first (SummarizeStage repeats the same detection), so that the checks, the band
  // fits and the ledger all use it.
  const hz::SteadyStateResult steady = hz::DetectSteadyState(in.strain, {in.mu, in.height}, in.flagged_strains);
  const double steady_from = steady.start_strain;

  std::vector<const dem::Snapshot*> steady_snaps;
  std::size_t done = 0;
  for (const auto& s : snaps) {
    hz::Profile p = hz::ComputeProfile(s, cg, grid);
    const hz::BalanceReport check = hz::CheckBalances(s, p);
    if (s.strain >= steady_from - 1e-12) {
      in.snapshot_checks.push_back(check);
      steady_snaps.push_back(&s);
    }
    in.profiles.push_back(std::move(p));
    in.profile_strain.push_back(s.strain);
    ++done;
    Progress(o, "homogenize: stage " + std::to_string(k) + ": profiles " + std::to_string(done) + "/" +
                    std::to_string(snaps.size()), done == snaps.size());
  }
  std::vector<const dem::Snapshot*> all_snaps;
  for (const auto& s : snaps) all_snaps.push_back(&s);
  in.band_fits = hz::BandFitsByWindow(all_snaps, steady_from, o.band_window, grid.y_bottom, grid.y_top);

  // Energy ledger over the steady window and over the whole stage (docs/theory/homogenization.md#energy-dissipation-split).
  std::size_t first_steady = rows.front();
  for (std::size_t i : rows) {
    if (r.ts.Column("strain")[i] >= steady_from - 1e-12) {
      first_steady = i;
      break;
    }
  }
  in.steady_ledger = hz::LedgerBetween(Record(r.ts, first_steady), Record(r.ts, rows.back()));
  // The stage starts where the previous one ended (its last row), or at the first row of the run.
  const std::size_t stage_start = rows.front() > 0 ? rows.front() - 1 : rows.front();
  const hz::DissipationLedger stage_ledger = hz::LedgerBetween(Record(r.ts, stage_start), Record(r.ts, rows.back()));

  const dem::Snapshot& first = snaps.front();
  in.d50 = hz::MedianDiameter(first.particles);
  double rsum = 0.0;
  for (double x : first.particles.radius) rsum += x;
  in.r_mean = rsum / static_cast<double>(std::max<std::size_t>(1, first.particles.size()));
  in.solid_density = r.scene.material.density;
  in.pressure = spec.normal_stress;
  in.plate_velocity = spec.velocity;
  in.h0 = r.ts.Column("height")[stage_start];
  in.stage_strain = spec.strain;
  in.rolling_friction = r.scene.effects.rolling_resistance ? r.scene.material.rolling_friction : 0.0;
  if (r.scene.effects.rolling_resistance && r.scene.effects.rolling_damping) {
    in.rolling_damping = r.scene.material.rolling_damping;
    in.rolling_damping_effective = in.rolling_damping * dem::ComputeStepBounds(r.scene).rolling_dashpot_fraction;
  }
  in.energy_tolerance = 0.01;

  // Initial state: K0 from the end-of-compaction profile, affine moduli from its contacts.
  const dem::Snapshot* compacted = CompactionSnapshot(r, k);
  std::optional<std::pair<double, double>> k0;
  int compress_stage = -1;
  if (compacted != nullptr) {
    compress_stage = compacted->stage;
    k0 = hz::K0FromProfile(hz::ComputeProfile(*compacted, cg, hz::GridFor(*compacted, cg)));
  }
  hz::HertzMindlinMaterial material;
  material.young = r.scene.material.youngs_modulus;
  material.poisson = r.scene.material.poisson_ratio;
  material.rolling_friction = r.scene.effects.rolling_resistance ? r.scene.material.rolling_friction : 0.0;
  material.rolling = hz::RollingStiffness::kAi2011;  // the DEM's EPSD law (README: k_r = 2.25 k_n mu_r^2 R*^2)
  const dem::Snapshot& elastic_state = compacted != nullptr ? *compacted : first;
  in.affine = hz::AffineEstimate(elastic_state, material);

  // G from the first shear stage's initial response, K from the compaction before it.
  int first_shear = -1;
  for (std::size_t j = 0; j < r.scene.stages.size(); ++j) {
    if (r.scene.stages[j].type == dem::StageSpec::Type::kShear) {
      first_shear = static_cast<int>(j);
      break;
    }
  }
  const std::vector<std::size_t> shear0 = StageRows(r.ts, first_shear);
  // Signed shear stress for the modulus: (F_top_x - F_bot_x) / (2A), positive in steady shear.
  std::vector<double> tau_signed;
  for (std::size_t i : shear0) tau_signed.push_back(0.5 * (r.ts.Column("top_fx")[i] - r.ts.Column("bottom_fx")[i]) / area);
  const hz::ModulusEstimate g = hz::ShearModulusFromSeries(Pick(r.ts.Column("stage_strain"), shear0), tau_signed);
  if (g.found) in.g_measured = g.value;
  hz::ModulusEstimate kmod;
  if (compress_stage >= 0 && k0) {
    const std::vector<std::size_t> crow = StageRows(r.ts, compress_stage);
    std::vector<double> ctau, csn, cmu;
    hz::PlateSeries(Pick(r.ts.Column("top_fx"), crow), Pick(r.ts.Column("bottom_fx"), crow),
                    Pick(r.ts.Column("top_fy"), crow), Pick(r.ts.Column("bottom_fy"), crow), area, &ctau, &csn, &cmu);
    kmod = hz::ConfinementModulus(csn, Pick(r.ts.Column("height"), crow),
                                  r.scene.stages[static_cast<std::size_t>(compress_stage)].normal_stress,
                                  0.5 * (k0->first + k0->second));
    if (kmod.found) in.k_measured = kmod.value;
  }

  StageResult res;
  res.stage = k;
  res.summary = hz::SummarizeStage(in);
  hz::ParameterSet& params = res.summary.params;
  // Provenance of the initial-state numbers: they come from other stages than k.
  if (g.found) {
    params.Set("G", g.value, g.standard_error, Prov(r, first_shear, g.strain_begin, g.strain_end, g.method));
  }
  if (kmod.found) {
    params.Set("K", kmod.value, kmod.standard_error, Prov(r, compress_stage, kNaN, kNaN, kmod.method));
  }
  if (k0) {
    const std::string m = "K0FromProfile: bulk mean sigma_xx/sigma_yy (sigma_zz/sigma_yy) of the end-of-compaction snapshot";
    params.Set("K0_x", k0->first, kNaN, Prov(r, compress_stage, compacted->strain, compacted->strain, m));
    params.Set("K0_z", k0->second, kNaN, Prov(r, compress_stage, compacted->strain, compacted->strain, m));
  }
  for (const char* key : {"G_voigt", "Gc_voigt"}) {
    if (params.Has(key)) {
      hz::Parameter p = params.Get(key);
      p.provenance.stage = compacted != nullptr ? compress_stage : k;
      p.provenance.method += compacted != nullptr ? " on the end-of-compaction snapshot" : " on the stage's first snapshot";
      params.Set(key, p.value, p.standard_error, p.provenance);
    }
  }
  params.source()["scene"] = r.scene.source;
  params.source()["scene_name"] = r.scene.name;
  params.source()["kernel"] = o.kernel;
  params.source()["width_m"] = grid.spacing * 4.0;

  // Steady-window profile statistics with the summary's block length (docs/theory/homogenization.md#steady-state-and-uncertainty), to disk.
  std::vector<hz::Profile> steady_profiles;
  std::vector<double> ps;
  for (std::size_t j = 0; j < in.profiles.size(); ++j) {
    if (in.profile_strain[j] >= res.summary.steady.start_strain) {
      steady_profiles.push_back(in.profiles[j]);
      ps.push_back(in.profile_strain[j]);
    }
  }
  int block = 1;
  if (ps.size() >= 2) {
    const double dps = (ps.back() - ps.front()) / static_cast<double>(ps.size() - 1);
    block = std::max(1, static_cast<int>(std::ceil(res.summary.mu.decorrelation_strain / std::max(dps, 1e-300))));
  }
  if (!steady_profiles.empty()) {
    const hz::ProfileStatistics stats = hz::BlockAverage(steady_profiles, block);
    std::optional<hz::WindowProfile> window;
    if (steady_snaps.size() >= 2) {
      window = hz::ComputeWindowProfile(*steady_snaps.front(), *steady_snaps.back(), cg, grid);
    }
    fs::create_directories(fs::path(r.dir) / "profiles");
    const std::string base = (fs::path(r.dir) / "profiles" / ("stage_" + std::to_string(k))).string();
    hz::WriteProfileCsv(base + ".csv", stats.mean, &stats.standard_error);
    if (window) hz::WriteWindowProfileCsv(base + "_window.csv", *window);
    hz::ProfileGroupInfo info;
    info.stage = k;
    info.strain_begin = ps.front();
    info.strain_end = ps.back();
    info.snapshots = static_cast<int>(steady_profiles.size());
    info.block_length = block;
    info.kernel = o.kernel;
    info.width = hz::ResolveWidth(first, cg);
    const fs::path h5 = fs::path(r.dir) / "run.h5";
    if (fs::exists(h5)) hz::WriteProfilesH5(h5.string(), info, stats, window ? &*window : nullptr);
    hz::WriteProfileVtr(r.dir, info, stats);
    res.extra += Fmt("  profiles: %.0f steady snapshots, blocks of %.0f -> ", static_cast<double>(steady_profiles.size()),
                     static_cast<double>(block)) +
                 base + ".csv, run.h5:/profiles/stage_" + std::to_string(k) + "\n";
  }

  // Lines the library summary does not print.
  const hz::EnergyBalance stage_balance = hz::CheckEnergyBalance(stage_ledger, 0.01);
  const hz::StageSummary& sum = res.summary;
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json& c = res.checks;
  c["stage"] = k;
  c["steady"] = {{"found", sum.steady.steady}, {"strain_begin", sum.steady.start_strain},
                 {"strain_end", sum.steady.end_strain}, {"reason", sum.steady.reason}};
  const gouge::SteadyValue& sv = sum.steady.value;
  c["mu_ss"] = {{"value", num(sum.mu.mean)},
                {"standard_error", num(sum.mu.standard_error)},
                {"spread", num(sv.spread)},
                {"correlation_strain", num(sv.correlation_strain)},
                {"correlation_lengths", num(sv.correlation_lengths)},
                {"batch_error", num(sv.batch_error)},
                {"spectral_error", num(sv.spectral_error)},
                {"needed_strain", num(sv.needed_strain)},
                {"needed_is_lower_bound", sv.needed_is_lower_bound},
                {"transient_strain", num(sv.transient_strain)},
                {"min_correlation_lengths", gouge::kMinCorrelationLengths},
                {"text", sv.Text()}};
  c["band"] = {{"t_b", num(sum.band.t_b)}, {"se_t_b", num(sum.band.se_t_b)}, {"windows", sum.band.windows},
               {"wall_attached", sum.band.wall_attached}};
  c["c1"] = {{"shear_mismatch", num(sum.c1_shear_mismatch)}, {"shear_standard_error", num(sum.c1_shear_error)},
             {"normal_mismatch", num(sum.c1_normal_mismatch)}, {"snapshots", in.snapshot_checks.size()}};
  c["identities"] = {{"c2", num(sum.worst_c2)}, {"c3", num(sum.worst_c3)}, {"c4", num(sum.worst_c4)}};
  if (sum.profile_check) {
    c["steady_profile"] = {{"shear_max_deviation_se", num(sum.profile_check->shear_max_deviation)},
                           {"normal_max_deviation_se", num(sum.profile_check->normal_max_deviation)},
                           {"shear_gradient", num(sum.profile_check->shear_gradient)},
                           {"moment_residual_rms", num(sum.profile_check->moment_residual_rms)}};
  }
  if (sum.energy) {
    c["energy_steady"] = {{"plate_work", num(sum.energy->input)}, {"accounted", num(sum.energy->accounted)},
                          {"relative_residual", num(sum.energy->relative_residual)}, {"closed", sum.energy->closed}};
  }
  c["energy_stage"] = {{"plate_work", num(stage_balance.input)}, {"accounted", num(stage_balance.accounted)},
                       {"relative_residual", num(stage_balance.relative_residual)}, {"closed", stage_balance.closed}};
  if (sum.fractions) {
    c["dissipation_fractions"] = {{"sliding", sum.fractions->sliding},
                                  {"rolling_plastic", sum.fractions->rolling_plastic},
                                  {"rolling_viscous", sum.fractions->rolling_viscous},
                                  {"normal_viscous", sum.fractions->normal_viscous},
                                  {"tangential_viscous", sum.fractions->tangential_viscous},
                                  {"chi_r", sum.fractions->chi_r}, {"chi_v", sum.fractions->chi_v}};
  }
  c["failures"] = sum.failures;
  res.extra += "  whole stage: " + stage_balance.Summary() + "\n";
  res.extra += Fmt("  C1 normal: layer-mean sigma_yy vs F_top_y/A mismatch %+.2e; C4 mass: worst %.1e\n",
                   res.summary.c1_normal_mismatch, res.summary.worst_c4);
  if (g.found) {
    res.moduli += Fmt("  G = %.4g Pa (stage %.0f): ", g.value, first_shear) + g.method + "\n";
  } else {
    res.moduli += "  G: not measured (no rising tau at the start of the first shear stage)\n";
  }
  if (kmod.found) {
    res.moduli += Fmt("  K = %.4g +- %.2g Pa", kmod.value, kmod.standard_error) + Fmt(" (stage %.0f): ", compress_stage) +
                 kmod.method + "\n";
  } else {
    res.moduli += "  K: not measured (no compaction branch from 0.5 P to P with 3 rows in the time series)\n";
  }
  if (k0) res.moduli += Fmt("  K0_x = %.3f, K0_z = %.3f (end of compaction, stage %.0f)\n", k0->first, k0->second, compress_stage);
  return res;
}

// Scenes of the same parameters: identical resolved TOML apart from the seed.
void CheckSameScene(const RunData& a, const RunData& b) {
  dem::Scene x = a.scene, y = b.scene;
  x.seed = y.seed = 0;
  x.source = y.source = "";  // the resolved TOML names its source file in a comment
  if (dem::ResolvedSceneToml(x) != dem::ResolvedSceneToml(y)) {
    throw InputError("command line", "RUN_DIR", b.dir,
                     "run folders of the same scene differing only in scene.seed (" + a.dir + " has another scene)");
  }
  if (a.scene.seed == b.scene.seed) {
    throw InputError("command line", "RUN_DIR", b.dir,
                     "run folders of different seeds (" + a.dir + " has the same seed " + std::to_string(a.scene.seed) + ")");
  }
}

void WriteText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw InputError(path.string(), "", "", "a writable path");
  }
  fs::rename(tmp, path);
}

// The rate law mu(I) over the run's shear stages (the last summary of each stage is this run's), added
// to every stage's parameters when the data choose one; returns the summary line.
std::string AddRateLaw(const RunData& r, const std::vector<int>& stages, std::map<int, std::vector<hz::StageSummary>>* by_stage) {
  if (stages.size() < 2) return "";
  std::vector<hz::RatePoint> points;
  for (int k : stages) {
    const hz::StageSummary& m = (*by_stage)[k].back();
    hz::RatePoint q;
    q.stage = k;
    q.mu = m.mu.mean;
    q.se = m.mu.standard_error;
    q.steady = m.steady.steady;
    const char* key = m.params.Has("inertial_number_band") ? "inertial_number_band" : "inertial_number";
    q.inertial = m.params.Has(key) ? m.params.Get(key).value : kNaN;
    points.push_back(q);
  }
  const hz::MuOfIFit fit = hz::FitMuOfI(points);
  std::string list, out;
  for (int k : fit.stages) list += (list.empty() ? "" : ", ") + std::to_string(k);
  std::string left;
  for (int k : fit.left_out) left += (left.empty() ? "" : ", ") + std::to_string(k);
  out = "rate law over stages " + (list.empty() ? std::string("(none)") : list) +
        (left.empty() ? "" : " (not steady, left out: " + left + ")") + ": " + fit.why + "\n";
  if (!fit.chosen) return out;
  out += "  " + fit.law.Text() + "\n";
  hz::Provenance prov = Prov(r, -1, kNaN, kNaN, "");
  prov.method = "weighted fit of steady mu_ss against the band inertial number over stages " + list + ": " + fit.why;
  for (int k : stages) {
    hz::ParameterSet& p = (*by_stage)[k].back().params;
    const MuOfI& law = fit.law;
    if (law.form == MuOfI::Form::kLogarithmic) {
      p.Set("mu_I_ref", law.mu_ref, fit.se_mu_ref, prov);
      p.Set("mu_I_slope", law.slope, fit.se_slope, prov);
      p.Set("I_ref", law.i_ref, 0.0, prov);
    } else {
      p.Set("mu_I_s", law.mu_s, fit.se_mu_s, prov);
      p.Set("mu_I_2", law.mu_2, fit.se_mu_2, prov);
      p.Set("I_0", law.i0, fit.se_i0, prov);
    }
    p.Set("I_min", law.i_min, 0.0, prov);
    p.Set("I_max", law.i_max, 0.0, prov);
  }
  return out;
}

int Run(const Options& o) {
  std::vector<RunData> runs;
  for (std::size_t i = 0; i < o.run_dirs.size(); ++i) {
    // Validate every folder and the stage before the long work.
    if (!fs::is_directory(o.run_dirs[i])) {
      throw InputError("command line", "RUN_DIR", o.run_dirs[i], "an existing run folder written by `gouge run --out`");
    }
  }
  // The stage against the first run's scene, before the long work of reading snapshots.
  const fs::path first_scene = fs::path(o.run_dirs.front()) / "scene.toml";
  if (!fs::exists(first_scene)) {
    throw InputError(first_scene.string(), "", "", "a run folder with scene.toml (written by `gouge run`)");
  }
  const dem::Scene scene = dem::ParseSceneFile(first_scene.string());
  std::vector<int> stages;
  if (o.stage >= 0) {
    if (o.stage >= static_cast<int>(scene.stages.size()) ||
        scene.stages[static_cast<std::size_t>(o.stage)].type != dem::StageSpec::Type::kShear) {
      throw InputError("command line", "--stage", std::to_string(o.stage),
                       "the index of a shear stage of the scene: " + StageList(scene));
    }
    stages.push_back(o.stage);
  } else {
    for (std::size_t k = 0; k < scene.stages.size(); ++k) {
      if (scene.stages[k].type == dem::StageSpec::Type::kShear) stages.push_back(static_cast<int>(k));
    }
    if (stages.empty()) throw InputError(scene.source, "stages", "", "at least one shear stage to homogenize");
  }
  for (std::size_t i = 0; i < o.run_dirs.size(); ++i) {
    runs.push_back(ReadRun(o.run_dirs[i], o, i, o.run_dirs.size()));
    if (i > 0) CheckSameScene(runs.front(), runs.back());
  }

  bool ok = true;
  std::string text;
  std::map<int, std::vector<hz::StageSummary>> by_stage;
  for (const RunData& r : runs) {
    text += "homogenize " + r.dir + " (scene " + r.scene.name + ", seed " + std::to_string(r.scene.seed) + ")\n";
    std::string run_text;
    nlohmann::json checks = {{"run", r.dir}, {"seed", r.scene.seed}, {"stages", nlohmann::json::array()}};
    std::string table =
        "summary  stage  mu_ss +- SE          steady  t_b/d50 +- SE   sliding/roll.pl./roll.visc. %   C1 shear   "
        "C5 steady  checks\n";
    std::string moduli;
    for (int k : stages) {
      StageResult s = AnalyzeStage(r, k, o);
      checks["stages"].push_back(s.checks);
      run_text += s.summary.Text() + s.extra;
      moduli = s.moduli;
      const hz::StageSummary& m = s.summary;
      const double d50 = m.params.Has("d50") ? m.params.Get("d50").value : kNaN;
      char row[512], mu_col[32];
      if (m.steady.steady) {
        std::snprintf(mu_col, sizeof mu_col, "%.4f +- %.4f", m.mu.mean, m.mu.standard_error);
      } else {
        std::snprintf(mu_col, sizeof mu_col, "not steady (%.3f)", m.mu.mean);
      }
      std::snprintf(row, sizeof row, "         %5d  %-19s %-6s  %5.2f +- %4.2f     %4.1f / %4.1f / %4.1f             %+.1e   %+.1e   %s\n",
                    k, mu_col, m.steady.steady ? "yes" : "NO", m.band.t_b / d50,
                    m.band.se_t_b / d50, m.fractions ? 100 * m.fractions->sliding : kNaN,
                    m.fractions ? 100 * m.fractions->rolling_plastic : kNaN,
                    m.fractions ? 100 * m.fractions->rolling_viscous : kNaN, m.c1_shear_mismatch,
                    m.energy ? m.energy->relative_residual : kNaN, m.ok() ? "ok" : "FAILED");
      table += row;
      ok = ok && s.summary.ok();
      by_stage[k].push_back(std::move(s.summary));
    }
    run_text += "initial state (all stages):\n" + moduli + table;
    run_text += AddRateLaw(r, stages, &by_stage);
    for (int k : stages) {
      hz::WriteParams((fs::path(r.dir) / ("params_stage_" + std::to_string(k) + ".json")).string(),
                      by_stage[k].back().params);
    }
    // params.json of the run: the selected stage, or the last shear stage (the fastest in quick.toml).
    hz::WriteParams((fs::path(r.dir) / "params.json").string(), by_stage[stages.back()].back().params);
    WriteText(fs::path(r.dir) / "homogenize_summary.txt", run_text);
    WriteText(fs::path(r.dir) / "homogenize_checks.json", checks.dump(2) + "\n");
    text += run_text;
  }
  std::string params_path = o.params_path;
  if (runs.size() > 1) {
    text += "ensemble of " + std::to_string(runs.size()) + " seeds:\n";
    for (int k : stages) {
      const hz::ParameterSet e = hz::CombineSeedParameters(by_stage[k]);
      const hz::Parameter& m = e.Get("mu_ss");
      text += Fmt("  stage %.0f: mu_ss = %.4f +- %.4f (mean over seeds, s_between/sqrt(N))", k, m.value, m.standard_error);
      text += "; " + m.provenance.method + "\n";
      if (k == stages.back()) {
        if (params_path.empty()) params_path = (fs::path(runs.front().dir) / "params_ensemble.json").string();
        hz::WriteParams(params_path, e);
      }
    }
  } else if (!params_path.empty()) {
    hz::WriteParams(params_path, by_stage[stages.back()].back().params);
  }
  if (params_path.empty()) params_path = (fs::path(runs.front().dir) / "params.json").string();
  text += "params: " + params_path + " (stage " + std::to_string(stages.back()) + "), per stage params_stage_K.json\n";
  text += ok ? "homogenize: all checks passed\n" : "homogenize: CHECKS FAILED (see FAILED lines above)\n";
  std::printf("%s", text.c_str());
  std::fflush(stdout);
  return ok ? 0 : 1;
}

}  // namespace

void AddHomogenizeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "homogenize",
      "coarse-grained profiles, steady-state statistics, dissipation split, band thickness, balance checks and "
      "params.json from run folders (several folders: an ensemble over seeds of the same scene)");
  static Options o;
  cmd->add_option("run_dirs", o.run_dirs, "run folder(s) written by `gouge run` (same scene, different seeds)")
      ->required();
  cmd->add_option("--stage", o.stage, "analyse only this shear stage (index in the scene); default: every shear stage")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--kernel", o.kernel, "coarse-graining function: gaussian (default), lucy, heaviside");
  cmd->add_option("--width", o.width,
                  "kernel standard deviation w in m; default 0.5 d50 (removes grain layering, "
                  "biases bands of >= 6 d50 by < 2 %)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--band-window", o.band_window,
                  "strain window of each erf band fit (bands wander: fitted per window, then averaged)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--params", o.params_path,
                  "where to write the params.json of the selected (or last) shear stage; default RUN_DIR/params.json, "
                  "for several runs RUN_DIR/params_ensemble.json of the first");
  cmd->add_flag("--quiet", o.quiet, "no progress lines");
  cmd->callback([] {
    hz::ParseKernel(o.kernel, "command line: --kernel");
    const int code = Run(o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace gouge::apps
