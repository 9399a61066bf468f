// `gouge cosserat PARAMS.json --out DIR`: the 1D Cosserat shear layer from a parameter record.
// Wiring only: settings and parameters are read and checked in cosserat/params, the solve is
// cosserat/run, the files are cosserat/output. PETSc is initialised and finalised here; options the
// CLI does not know (-snes_monitor, -cosserat_ksp_type, ...) are handed to PETSc.
#include <petscsys.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "common/mpi_leak_pause.h"
#include "cosserat/errors.h"
#include "cosserat/output.h"
#include "cosserat/params.h"
#include "cosserat/run.h"

namespace gouge::apps {

namespace {

namespace cs = gouge::cosserat;
namespace fs = std::filesystem;

struct CosseratOptions {
  std::string params, out, config;
  int cells = 0;
  double strain_max = 0, dgamma = 0;
  bool strain_max_given = false, dgamma_given = false;  // given on the command line (any value)
  std::vector<double> profiles_at;
  bool force = false;
};

const char* BcName(cs::RotationBc bc) {
  switch (bc) {
    case cs::RotationBc::kLocked: return "locked (omega = 0)";
    case cs::RotationBc::kFollow: return "follow (omega = Omega)";
    case cs::RotationBc::kFree: return "free (mu_zy = 0)";
    case cs::RotationBc::kRatio: return "ratio (omega = eta Omega)";
  }
  return "?";
}

// Writes profiles and progress on rank 0 as the run goes.
class Writer : public cs::RunObserver {
 public:
  Writer(const std::string& dir, const cs::SolverSettings& s, int rank, double strain_total)
      : dir_(dir), settings_(s), rank_(rank), total_(strain_total), start_(Clock::now()) {}

  void OnStep(const cs::StepRecord& r) override {
    steps_.push_back(r);
    done_ += std::abs(r.dgamma);
    if (rank_ != 0) return;
    if (steps_.size() % 200 == 0) cs::WriteFileAtomic(dir_ + "/response.csv", cs::ResponseCsv(steps_));
    const double t = Seconds();
    if (t - last_print_ > 0.5) {
      last_print_ = t;
      const double eta = done_ > 0 ? t * (total_ - done_) / done_ : 0;
      std::fprintf(stderr, "\r  step %6ld  strain %.5f  tau/sigma_n %.4f  Newton %2d  cuts %ld  ETA %6.1f s   ",
                   r.step, r.strain, r.stress_ratio, r.iterations, cuts_, eta);
    }
  }
  void OnCut(long step, double strain, double dgamma, const cs::SolveInfo& info) override {
    ++cuts_;
    if (rank_ == 0)
      std::fprintf(stderr, "\n  step %ld at strain %.6g: %s after %d iterations, cutting the step %.3g -> %.3g\n",
                   step, strain, info.reason_name.c_str(), info.iterations, dgamma, 0.5 * dgamma);
  }
  void OnProfile(const cs::ProfileRecord& rec) override {
    if (rank_ != 0) return;
    cs::CheckFinite(rec);
    const std::string k = std::to_string(rec.index);
    cs::WriteFileAtomic(dir_ + "/profile_" + k + ".csv", cs::NodalProfileCsv(rec.profile));
    cs::WriteFileAtomic(dir_ + "/profile_gp_" + k + ".csv", cs::PointProfileCsv(rec.profile));
    profiles_.push_back(rec);
    cs::WriteFileAtomic(dir_ + "/band.csv", cs::BandCsv(profiles_));
    if (settings_.write_vtk) {
      const std::string name = "profiles_" + k + ".vtr";
      cs::WriteVtr(dir_ + "/" + name, rec.profile);
      vtr_.emplace_back(rec.strain, name);
      cs::WritePvd(dir_ + "/profiles.pvd", vtr_);
    }
  }
  void Finish() {
    if (rank_ != 0) return;
    std::fprintf(stderr, "\n");
    cs::WriteFileAtomic(dir_ + "/response.csv", cs::ResponseCsv(steps_));
    if (settings_.write_hdf5) cs::WriteHdf5(dir_ + "/cosserat.h5", steps_, profiles_);
  }
  const std::vector<cs::StepRecord>& Steps() const { return steps_; }
  const std::vector<cs::ProfileRecord>& Profiles() const { return profiles_; }
  double Seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

 private:
  using Clock = std::chrono::steady_clock;
  std::string dir_;
  cs::SolverSettings settings_;
  int rank_;
  double total_, done_ = 0, last_print_ = -1;
  long cuts_ = 0;
  Clock::time_point start_;
  std::vector<cs::StepRecord> steps_;
  std::vector<cs::ProfileRecord> profiles_;
  std::vector<std::pair<double, std::string>> vtr_;
};

std::string ResolvedJson(const cs::ParamsFile& p, const cs::SolverSettings& s, const cs::LayerSetup& l,
                         const std::vector<cs::Stage>& stages, const std::string& petsc_options) {
  nlohmann::json j;
  const cs::Material& m = l.material;
  j["params_file"] = p.source;
  j["settings_file"] = s.source;
  j["petsc_options"] = petsc_options;
  j["layer"] = {{"height_m", l.height}, {"normal_stress_Pa", l.normal_stress}, {"K0", l.K0}, {"cells", l.cells},
                {"rotation_bottom", BcName(l.rotation_bottom)}, {"rotation_top", BcName(l.rotation_top)},
                {"eta", l.eta_bottom}, {"imperfection", l.imperfection}, {"imperfection_y0_m", l.imperfection_y0},
                {"imperfection_width_m", l.imperfection_width}, {"rtol", l.rtol}, {"atol_Pa", l.atol > 0 ? l.atol : 1e-11 * l.normal_stress}};
  j["material"] = {{"K_Pa", m.K}, {"G_Pa", m.G}, {"Gc_Pa", m.Gc}, {"R_m", m.R}, {"M0_N", m.M0},
                   {"M_N", m.BendingModulus()}, {"L", {m.L1, m.L2, m.L3}}, {"h", {m.h1, m.h2, m.h3, m.h4}},
                   {"friction_law", s.friction_law}, {"mu_peak", m.mu_peak}, {"mu_ss", m.mu_ss},
                   {"gamma_s", m.gamma_s}, {"mu_hardening", m.h_mu}, {"mu_floor", m.mu_floor},
                   {"dilatancy_law", s.dilatancy_law}, {"beta_peak", m.beta_peak}, {"gamma_beta", m.gamma_beta},
                   {"cohesion_Pa", m.cohesion},
                   {"rate_law", m.rate_law ? m.mu_of_i.Text() : std::string("off (rate-independent)")},
                   {"mechanisms", m.two_mechanism ? "two (sliding and rolling)" : "single surface"},
                   {"mu_rho", m.mu_rho}};
  nlohmann::json st = nlohmann::json::array();
  for (const cs::Stage& x : stages) st.push_back({{"strain", x.strain}, {"velocity_m_s", x.velocity}});
  j["stages"] = st;
  j["step_control"] = {{"dgamma", s.control.dgamma}, {"dgamma_min", s.control.dgamma_min},
                       {"dgamma_max", s.control.dgamma_max}};
  j["profiles_at"] = s.profiles_at;
  return j.dump(2) + "\n";
}

// Exit code of a solve that stopped before the end of its stages (SolverError) with its results so far
// written: callers (gouge compare) go on with them, flagged, instead of losing the run.
constexpr int kStoppedEarly = 3;

// outcome.json: whether the solve reached the end of its stages, where it stopped and why.
std::string OutcomeJson(bool completed, const std::vector<cs::StepRecord>& steps, double strain_target,
                        const std::string& reason) {
  nlohmann::json j;
  j["completed"] = completed;
  j["strain_reached"] = steps.empty() ? 0.0 : steps.back().strain;
  j["strain_target"] = strain_target;  // the last stage's strain
  j["steps"] = steps.size();
  j["reason"] = reason;
  return j.dump(2) + "\n";
}

void RunCosserat(const CosseratOptions& o, const std::vector<std::string>& extras) {
  // Settings: TOML over defaults, then the command line.
  cs::SolverSettings settings = o.config.empty() ? cs::SolverSettings{} : cs::LoadSolverSettings(o.config);
  if (o.cells > 0) settings.cells = o.cells;
  // a value given is used or refused, never replaced by the default
  auto positive = [](bool given, double v, const char* name, const char* allowed) {
    if (given && !(std::isfinite(v) && v > 0.0)) throw InputError("command line", name, cs::FormatValue(v), allowed);
  };
  positive(o.strain_max_given, o.strain_max, "--strain-max", "a finite shear strain > 0");
  positive(o.dgamma_given, o.dgamma, "--dgamma", "a finite strain step > 0");
  if (o.strain_max_given) {
    settings.strain_max = o.strain_max;
    settings.stages.clear();
  }
  if (o.dgamma_given) {
    settings.control.dgamma = o.dgamma;
    settings.control.dgamma_max = std::max(settings.control.dgamma_max, o.dgamma);
    settings.control.dgamma_min = std::min(settings.control.dgamma_min, 0.5 * o.dgamma);
  }
  if (!o.profiles_at.empty()) settings.profiles_at = o.profiles_at;
  if (o.cells < 0) throw InputError("command line", "--cells", std::to_string(o.cells), "[4, 1000000]");
  settings.source = o.config.empty() ? "command line" : o.config;
  cs::ValidateSettings(settings);
  std::vector<std::string> warnings;
  const cs::ParamsFile params = cs::LoadParams(o.params, &warnings);
  std::vector<cs::Stage> stages;
  const cs::LayerSetup setup = cs::MakeSetup(params, settings, &stages);
  // Output folder.
  if (fs::exists(o.out) && !fs::is_directory(o.out))
    throw InputError("command line", "--out", o.out, "a directory (this is a file)");
  if (fs::exists(o.out + "/response.csv") && !o.force)
    throw InputError("command line", "--out", o.out, "holds results already; pass --force to overwrite");
  fs::create_directories(o.out);
  // --force: the files of an earlier solve go first, so that a solve stopping early leaves none of its
  // predecessor's profiles beside its own
  for (const auto& entry : fs::directory_iterator(o.out)) {
    const std::string name = entry.path().filename().string();
    const bool ours = name == "response.csv" || name == "band.csv" || name == "cosserat.h5" || name == "outcome.json" ||
                      name == "resolved.json" || name == "profiles.pvd" || name.rfind("profile_", 0) == 0 ||
                      name.rfind("profiles_", 0) == 0;
    if (ours && entry.is_regular_file()) fs::remove(entry.path());
  }

  // PETSc with the unrecognised arguments as options.
  std::vector<std::string> args = {"gouge-cosserat"};
  std::string petsc_options;
  for (const std::string& e : extras) {
    args.push_back(e);
    petsc_options += (petsc_options.empty() ? "" : " ") + e;
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(args.size());
  char** argv_p = argv.data();
  {
    const gouge::LeakCheckPause pause;  // OpenMPI's own allocations (common/mpi_leak_pause.h)
    if (PetscInitialize(&argc, &argv_p, nullptr, "gouge cosserat: 1D Cosserat shear layer") != 0)
      throw std::runtime_error("cosserat: PETSc initialisation failed");
  }
  struct Finalize {
    ~Finalize() {
      const gouge::LeakCheckPause pause;
      PetscFinalize();
    }
  } finalize;
  int rank = 0, size = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  if (rank == 0) {
    for (const std::string& w : warnings) std::fprintf(stderr, "gouge cosserat: warning: %s\n", w.c_str());
    cs::WriteFileAtomic(o.out + "/resolved.json", ResolvedJson(params, settings, setup, stages, petsc_options));
    std::printf("gouge cosserat: H0 = %.4g mm, P = %.4g MPa, R = %.4g mm, %d cells (h = R/%.3g), %d rank%s\n",
                setup.height * 1e3, setup.normal_stress * 1e-6, setup.material.R * 1e3, setup.cells,
                setup.material.R > 0 ? setup.material.R / (setup.height / setup.cells) : 0.0, size,
                size > 1 ? "s" : "");
    std::printf("  rotation at the plates: %s; mu %.3f -> %.3f; M = %.4g N\n",
                setup.material.Classical() ? "none (classical limit, omega dropped)" : BcName(setup.rotation_bottom),
                setup.material.mu_peak, setup.material.mu_ss, setup.material.BendingModulus());
    if (setup.material.two_mechanism)
      std::printf("  sliding and rolling mechanisms, rolling friction mu_rho = %.4f\n", setup.material.mu_rho);
    if (setup.material.rate_law) std::printf("  steady friction from the rate law %s\n", setup.material.mu_of_i.Text().c_str());
  }
  double total = 0, g = 0;
  for (const cs::Stage& s : stages) {
    total += std::abs(s.strain - g);
    g = s.strain;
  }
  const double target = stages.empty() ? 0.0 : stages.back().strain;
  cs::Layer1D layer(PETSC_COMM_WORLD, setup);
  Writer writer(o.out, settings, rank, total);
  cs::RunSummary summary;
  try {
    summary = cs::RunLayer(layer, stages, settings.control, settings.profiles_at, &writer);
  } catch (const cs::SolverError& e) {
    writer.Finish();  // everything up to the last converged step, all finite
    if (rank == 0) {
      cs::WriteFileAtomic(o.out + "/outcome.json", OutcomeJson(false, writer.Steps(), target, e.what()));
      std::fprintf(stderr, "gouge cosserat: %s\n", e.what());
      std::fprintf(stderr, "gouge cosserat: stopped early: results up to the last converged step (strain %.4g of %.4g), "
                           "with a profile of that state, are in %s (exit code %d)\n",
                   writer.Steps().empty() ? 0.0 : writer.Steps().back().strain, target, o.out.c_str(), kStoppedEarly);
    }
    throw CLI::RuntimeError(kStoppedEarly);
  }
  writer.Finish();
  if (rank != 0) return;
  cs::WriteFileAtomic(o.out + "/outcome.json", OutcomeJson(true, writer.Steps(), target, ""));
  // One-screen summary.
  const auto& steps = writer.Steps();
  const cs::StepRecord& last = steps.back();
  std::printf("gouge cosserat: done in %.1f s, %zu steps, %ld Newton iterations (%.2f per step), %ld step cuts\n",
              writer.Seconds(), steps.size(), summary.total_iterations,
              static_cast<double>(summary.total_iterations) / std::max<size_t>(steps.size(), 1), summary.cuts);
  std::printf("  peak stress ratio     %.4f at strain %.4g\n", summary.peak_ratio, summary.peak_strain);
  std::printf("  residual stress ratio %.4f at strain %.4g (mu_ss = %.4f)\n", last.stress_ratio, last.strain,
              setup.material.mu_ss);
  std::printf("  height %.6g mm (H0 %.6g mm); dissipation %.4g J/m2, rolling part %.3f; energy balance %.2e of the work\n",
              last.height * 1e3, setup.height * 1e3, last.dissipation,
              last.dissipation > 0 ? last.dissipation_rolling / last.dissipation : 0.0,
              last.work_external != 0 ? last.energy_balance / last.work_external : 0.0);
  for (const cs::ProfileRecord& p : writer.Profiles()) {
    if (!p.band.valid) {
      std::printf("  strain %-7.4g no band (%s)\n", p.strain, p.band.thickness > 0 ? "diffuse yielding" : "elastic");
      continue;
    }
    char in_r[48] = "";
    if (setup.material.R > 0) std::snprintf(in_r, sizeof in_r, " = %.3g R", p.band.thickness / setup.material.R);
    std::printf("  strain %-7.4g band t_b = %.4g mm%s = %.3g d50 = %.3g cells, centre %.4g mm%s\n", p.strain,
                p.band.thickness * 1e3, in_r, p.band.thickness / params.Get("d50"),
                p.band.thickness / (setup.height / setup.cells), p.band.centre * 1e3,
                p.band.wall_attached ? " (wall-attached)" : "");
  }
  std::printf("  files: %s/response.csv, band.csv, profile_*.csv, profile_gp_*.csv%s%s, resolved.json\n", o.out.c_str(),
              settings.write_hdf5 ? ", cosserat.h5" : "", settings.write_vtk ? ", profiles_*.vtr, profiles.pvd" : "");
}

}  // namespace

void AddCosseratCommand(CLI::App& app) {
  auto opts = std::make_shared<CosseratOptions>();
  CLI::App* cmd = app.add_subcommand("cosserat", "1D Cosserat shear layer (PETSc) from a params.json");
  cmd->add_option("params", opts->params, "params.json from `gouge homogenize` or hand-written")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", opts->out, "output folder")->required();
  cmd->add_option("--config", opts->config, "solver settings (TOML)")->check(CLI::ExistingFile);
  cmd->add_option("--cells", opts->cells, "number of elements (default H0/(R/4))");
  cmd->add_option("--strain-max", opts->strain_max, "shear strain U/H0 to reach (one stage)");
  cmd->add_option("--dgamma", opts->dgamma, "initial strain step");
  cmd->add_option("--profiles-at", opts->profiles_at, "strains of profile output, e.g. 0.1,0.5,1.0")->delimiter(',');
  cmd->add_flag("--force", opts->force, "overwrite results in --out");
  cmd->allow_extras();
  cmd->footer("Other arguments go to PETSc, e.g. -cosserat_snes_monitor -cosserat_ksp_type gmres.");
  cmd->callback([opts, cmd]() {
    opts->strain_max_given = cmd->count("--strain-max") > 0;
    opts->dgamma_given = cmd->count("--dgamma") > 0;
    RunCosserat(*opts, cmd->remaining());
  });
}

}  // namespace gouge::apps
