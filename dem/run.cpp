#include "dem/run.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dem/insertion.h"
#include "dem/restart.h"
#include "dem/scene_error.h"
#include "dem/servo.h"
#include "dem/time_step.h"
#include "dem/timeseries.h"
#include "dem/writers/run_h5.h"

namespace gouge::dem {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string Duration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  return buf;
}

double SolidVolume(const Scene& s) {
  const auto counts = GrainsPerClass(s);
  double v = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) v += counts[k] * 4.0 / 3.0 * M_PI * std::pow(s.radii[k], 3);
  return v;
}

// A packed layer's height estimate (solid fraction 0.6), for step counts before the run.
double ExpectedHeight(const Scene& s) { return SolidVolume(s) / (s.lx * s.lz * 0.6); }

void WriteTextAtomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    if (!out) throw std::runtime_error("write failed: " + tmp.string());
  }
  fs::rename(tmp, path);
}

void PrepareRunFolder(const Scene& scene, const RunOptions& o) {
  std::error_code ec;
  const fs::path dir(o.out_dir);
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw SceneError("command line", "--out", o.out_dir, "exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !o.force) {
      throw SceneError("command line", "--out", o.out_dir,
                       "run folder exists and is not empty: choose another folder or pass --force to overwrite");
    }
    if (o.force) {
      for (const char* f : {"timeseries.csv", "scene.toml", "summary.txt", "run.h5"}) fs::remove(dir / f, ec);
      fs::remove_all(dir / "restart", ec);
      fs::remove_all(dir / "snapshots", ec);
    }
  }
  fs::create_directories(dir / "restart", ec);
  if (ec) throw SceneError("command line", "--out", o.out_dir, "cannot create the run folder: " + ec.message());
  const fs::path probe = dir / ".gouge-write-test";
  {
    std::ofstream t(probe);
    if (!t) throw SceneError("command line", "--out", o.out_dir, "run folder is not writable");
  }
  fs::remove(probe, ec);
  (void)scene;
}

struct StageStats {
  std::vector<double> mu, sigma, height, omega, coord;
  void Add(const TimeseriesRow& r) {
    mu.push_back(r.mu);
    sigma.push_back(r.normal_stress);
    height.push_back(r.height);
    omega.push_back(r.omega_rms);
    coord.push_back(r.coordination);
  }
  static void MeanStd(const std::vector<double>& v, double& mean, double& sd) {
    const std::size_t start = v.size() / 2;
    const std::size_t n = v.size() - start;
    mean = sd = 0.0;
    if (n == 0) return;
    for (std::size_t i = start; i < v.size(); ++i) mean += v[i];
    mean /= static_cast<double>(n);
    for (std::size_t i = start; i < v.size(); ++i) sd += (v[i] - mean) * (v[i] - mean);
    sd = n > 1 ? std::sqrt(sd / static_cast<double>(n - 1)) : 0.0;
  }
  void Fill(StageSummary& s) const {
    double dummy = 0.0;
    MeanStd(mu, s.mu_mean, s.mu_std);
    MeanStd(sigma, s.normal_stress_mean, s.normal_stress_std);
    MeanStd(height, s.height_mean, dummy);
    MeanStd(omega, s.omega_rms_mean, dummy);
    MeanStd(coord, s.coordination_mean, dummy);
    s.rows = static_cast<int>(mu.size());
  }
};

class StageRunner {
 public:
  StageRunner(const Scene& scene, const RunOptions& options)
      : scene_(scene), options_(options), scene_text_(ResolvedSceneToml(scene)) {}

  RunSummary Run() {
    PrepareRunFolder(scene_, options_);
    const fs::path dir(options_.out_dir);
    WriteTextAtomically(dir / "scene.toml", scene_text_);
    InsertedLayer layer = InsertGrains(scene_);
    Engine engine(scene_, std::move(layer.grains), layer.bottom_base_y, layer.top_base_y);
    TimeseriesWriter ts((dir / "timeseries.csv").string(), false);
    if (scene_.output_hdf5) h5_ = std::make_unique<RunH5Writer>(dir.string(), scene_text_, options_.command_line, false);
    RunProgress progress;
    progress.scene_hash = HashText(scene_text_);

    RunSummary summary;
    summary.grains = scene_.count;
    summary.kernel = engine.kernel().Name();
    const auto t0 = Clock::now();
    for (std::size_t k = 0; k < scene_.stages.size(); ++k) {
      progress.stage = static_cast<int>(k);
      progress.stage_start_step = engine.state().step;
      progress.stage_strain = 0.0;
      progress.next_output = 0.0;
      summary.stages.push_back(RunStage(engine, ts, progress, static_cast<int>(k)));
      WriteRestart((dir / "restart" / ("stage_" + std::to_string(k) + ".restart")).string(), engine.state(),
                   progress);
      if (options_.max_steps > 0 && engine.state().step >= options_.max_steps) break;
      if (options_.last_stage >= 0 && static_cast<int>(k) >= options_.last_stage) break;
    }
    summary.wall_seconds = Seconds(t0, Clock::now());
    summary.steps = engine.state().step;
    summary.neighbor_builds = engine.state().list.builds();
    summary.particle_steps_per_second =
        summary.wall_seconds > 0 ? static_cast<double>(summary.steps) * scene_.count / summary.wall_seconds : 0.0;
    WriteTextAtomically(dir / "summary.txt", FormatSummary(scene_, summary));
    return summary;
  }

 private:
  StageSummary RunStage(Engine& engine, TimeseriesWriter& ts, RunProgress& progress, int k) {
    const StageSpec& st = scene_.stages[k];
    EngineState& s = engine.state();
    const double area = scene_.lx * scene_.lz;
    Servo servo(scene_.servo_gain, scene_.servo_max_velocity, scene_.servo_integral_time, scene_.dt);
    servo.set_target(st.normal_stress * area);
    const bool shear = st.type == StageSpec::Type::kShear;
    if (!shear) s.servo_integral = 0.0;  // a new compression target: forget the learnt dilation rate
    servo.set_approach(!shear);
    s.bottom.velocity = Eigen::Vector3d(shear ? st.velocity : 0.0, 0.0, 0.0);

    StageSummary out;
    out.index = k;
    out.spec = st;
    StageStats stats;
    const auto t0 = Clock::now();
    auto last_progress = t0;
    const std::int64_t start_step = s.step;
    const double expected_steps = shear ? ShearStageSteps(scene_, st, engine.LayerHeight()) : 0.0;
    Eigen::Vector3d top_sum = Eigen::Vector3d::Zero(), bottom_sum = Eigen::Vector3d::Zero();
    std::int64_t sum_steps = 0;
    const double max_steps_stage = shear ? 0.0 : st.max_time / scene_.dt;
    constexpr std::size_t kSettleRows = 5;
    std::vector<double> settle_errors, settle_heights;
    progress.next_output = shear ? scene_.timeseries_strain : static_cast<double>(scene_.compress_output_steps);
    double next_snapshot = scene_.snapshot_strain;
    ContactSnapshot contacts;

    while (true) {
      const double height = engine.LayerHeight();
      const double dgamma = shear ? st.velocity * scene_.dt / height : 0.0;
      const std::int64_t stage_steps = s.step - start_step + 1;
      const bool last = shear ? progress.stage_strain + dgamma >= st.strain - 1e-12 : false;
      const bool output = shear ? (progress.stage_strain + dgamma >= progress.next_output - 1e-12 || last)
                                : stage_steps >= static_cast<std::int64_t>(progress.next_output);
      // shear: snapshots every snapshot_strain; compress: the contacts of every output step are kept and
      // the last one is written when the stage has settled
      const bool snapshot = h5_ && (shear ? scene_.snapshot_strain > 0.0 &&
                                                (progress.stage_strain + dgamma >= next_snapshot - 1e-12 || last)
                                          : output);
      StepRecord record;
      if (snapshot) {
        contacts = ContactSnapshot{};
        record.contacts = &contacts;
      }
      engine.Step(output || snapshot ? &record : nullptr);
      s.top.velocity.y() = servo.Velocity(s.top.force.y(), s.servo_integral);
      top_sum += s.top.force;
      bottom_sum += s.bottom.force;
      ++sum_steps;
      progress.stage_strain += dgamma;
      progress.strain += dgamma;

      bool done = last;
      if (snapshot && shear) {
        h5_->WriteSnapshot(engine.MakeSnapshot(k, progress.strain, std::move(contacts)));
        while (next_snapshot <= progress.stage_strain + 1e-12) next_snapshot += scene_.snapshot_strain;
      }
      if (output) {
        const TimeseriesRow row = MakeRow(engine, record, top_sum / sum_steps, bottom_sum / sum_steps, progress,
                                          servo.target(), k);
        ts.Write(row);
        if (h5_) h5_->AppendTimeseries(row);
        stats.Add(row);
        top_sum.setZero();
        bottom_sum.setZero();
        sum_steps = 0;
        CheckFinite(engine, row);
        if (shear) {
          while (progress.next_output <= progress.stage_strain + 1e-12) progress.next_output += scene_.timeseries_strain;
        } else {
          progress.next_output += static_cast<double>(scene_.compress_output_steps);
          // settled: the last kSettleRows rows all within the stress tolerance, the grains' rms speed
          // below settle_velocity and the height steady to 1e-4 over those rows
          const double v_rms = std::sqrt(2.0 * row.ke_translational / TotalMass(engine));
          settle_errors.push_back(std::abs(row.servo_error));
          settle_heights.push_back(row.height);
          bool settled = settle_errors.size() >= kSettleRows && v_rms < st.settle_velocity;
          for (std::size_t i = settle_errors.size() - std::min(settle_errors.size(), kSettleRows);
               settled && i < settle_errors.size(); ++i) {
            settled = settle_errors[i] < st.tolerance &&
                      std::abs(settle_heights[i] - row.height) < 1e-4 * row.height;
          }
          out.final_rms_velocity = v_rms;
          if (settled) {
            done = true;
            out.completed = true;
          } else if (static_cast<double>(stage_steps) >= max_steps_stage) {
            done = true;
            out.completed = false;
          }
        }
      }
      if (scene_.restart_every_steps > 0 && s.step % scene_.restart_every_steps == 0) {
        WriteRestart((fs::path(options_.out_dir) / "restart" / "latest.restart").string(), s, progress);
      }
      const auto now = Clock::now();
      if (options_.progress && Seconds(last_progress, now) >= scene_.progress_seconds) {
        last_progress = now;
        PrintProgress(engine, st, k, progress, s.step - start_step, expected_steps, Seconds(t0, now));
      }
      if (options_.max_steps > 0 && s.step >= options_.max_steps) done = true;
      if (shear && options_.max_shear_stage_steps > 0 && s.step - start_step >= options_.max_shear_stage_steps) done = true;
      if (done) {
        if (snapshot && !shear) h5_->WriteSnapshot(engine.MakeSnapshot(k, progress.strain, std::move(contacts)));
        break;
      }
    }
    if (shear) out.completed = progress.stage_strain >= st.strain - 1e-9;
    out.steps = s.step - start_step;
    out.sim_time = static_cast<double>(out.steps) * scene_.dt;
    out.wall_seconds = Seconds(t0, Clock::now());
    out.strain_reached = progress.stage_strain;
    stats.Fill(out);
    if (options_.progress && is_tty_) std::fprintf(stderr, "\n");
    return out;
  }

  static double TotalMass(const Engine& e) {
    double m = 0.0;
    for (double x : e.state().particles.m) m += x;
    return m;
  }

  TimeseriesRow MakeRow(const Engine& engine, const StepRecord& rec, const Eigen::Vector3d& top,
                        const Eigen::Vector3d& bottom, const RunProgress& progress, double target, int k) const {
    const EngineState& s = engine.state();
    const Particles& p = s.particles;
    const double area = scene_.lx * scene_.lz;
    TimeseriesRow r;
    r.step = s.step;
    r.time = s.time;
    r.stage = k;
    r.strain = progress.strain;
    r.stage_strain = progress.stage_strain;
    r.height = engine.LayerHeight();
    r.top_fx = top.x();
    r.top_fy = top.y();
    r.top_fz = top.z();
    r.bottom_fx = bottom.x();
    r.bottom_fy = bottom.y();
    r.bottom_fz = bottom.z();
    r.mu = std::abs(top.y()) > 0 ? std::abs(top.x()) / std::abs(top.y()) : 0.0;
    r.normal_stress = top.y() / area;
    r.shear_stress = std::abs(top.x()) / area;
    r.servo_error = target > 0 ? (top.y() - target) / target : 0.0;
    r.ke_translational = engine.TranslationalEnergy();
    r.ke_rotational = engine.RotationalEnergy();
    double wz = 0.0, wabs = 0.0, w2 = 0.0;
    for (int i = 0; i < p.size(); ++i) {
      wz += p.w(2, i);
      wabs += p.w.col(i).norm();
      w2 += p.w.col(i).squaredNorm();
    }
    const double n = std::max(1, p.size());
    r.omega_z_mean = wz / n;
    r.omega_abs_mean = wabs / n;
    r.omega_rms = std::sqrt(w2 / n);
    const int contacts = rec.particle_contacts + rec.plate_contacts;
    r.coordination = (2.0 * rec.particle_contacts + rec.plate_contacts) / n;
    r.sliding_fraction = contacts > 0 ? static_cast<double>(rec.sliding) / contacts : 0.0;
    r.rolling_fraction = contacts > 0 ? static_cast<double>(rec.rolling_at_cap) / contacts : 0.0;
    r.plate_work = s.plate_work;
    r.elastic_energy = rec.elastic_energy;
    r.dissipated_sliding = s.dissipation.sliding;
    r.dissipated_rolling_plastic = s.dissipation.rolling_plastic;
    r.dissipated_rolling_viscous = s.dissipation.rolling_viscous;
    r.dissipated_normal_viscous = s.dissipation.normal_viscous;
    r.dissipated_tangential_viscous = s.dissipation.tangential_viscous;
    const double held = r.ke_translational + r.ke_rotational + r.elastic_energy + s.dissipation.Total();
    r.energy_residual = s.plate_work - held;
    const double scale = std::max(std::abs(s.plate_work), held);
    r.energy_residual_rel = scale > 0 ? r.energy_residual / scale : 0.0;
    r.neighbor_builds = s.list.builds();
    return r;
  }

  void CheckFinite(const Engine& engine, const TimeseriesRow& row) const {
    const EngineState& s = engine.state();
    const bool finite = std::isfinite(row.ke_translational) && std::isfinite(row.ke_rotational) &&
                        std::isfinite(row.top_fy) && std::isfinite(row.height) && std::isfinite(row.elastic_energy);
    const double y_lo = engine.bottom_surface().MeanHeight(s.bottom.base_y) - engine.bottom_surface().height();
    const double y_hi = engine.top_surface().MeanHeight(s.top.base_y) + engine.top_surface().height();
    int escaped = -1;
    for (int i = 0; i < s.particles.size() && escaped < 0; ++i) {
      const double y = s.particles.x(1, i);
      if (!(y > y_lo && y < y_hi)) escaped = i;
    }
    if (!finite || escaped >= 0) {
      const fs::path path = fs::path(options_.out_dir) / "restart" / "failed.restart";
      RunProgress p;
      p.scene_hash = HashText(scene_text_);
      WriteRestart(path.string(), s, p);
      std::ostringstream msg;
      msg << "step " << s.step << ": ";
      if (!finite) msg << "the state turned non-finite (energy or plate force is NaN/inf)";
      else msg << "grain " << s.particles.id[escaped] << " left the gap between the plates";
      msg << ". The time step (" << scene_.dt << " s, " << scene_.dt_rayleigh_fraction
          << " of the Rayleigh step) is probably too large for this pressure and stiffness, or the servo "
             "too fast; lower time.dt / servo.gain. State saved in "
          << path.string();
      throw std::runtime_error(msg.str());
    }
  }

  void PrintProgress(const Engine& engine, const StageSpec& st, int k, const RunProgress& progress,
                     std::int64_t stage_steps, double expected_steps, double wall) const {
    const EngineState& s = engine.state();
    const double rate = wall > 0 ? stage_steps / wall : 0.0;
    char line[512];
    const double area = scene_.lx * scene_.lz;
    if (st.type == StageSpec::Type::kShear) {
      const double left = std::max(0.0, expected_steps - static_cast<double>(stage_steps));
      std::snprintf(line, sizeof line,
                    "stage %d/%zu shear %.4g um/s  step %lld  strain %.3f/%.3f  sigma_n %.4g MPa  mu %.3f  "
                    "H %.4g mm  %.3g steps/s  ETA %s",
                    k + 1, scene_.stages.size(), st.velocity * 1e6, static_cast<long long>(s.step),
                    progress.stage_strain, st.strain, s.top.force.y() / area * 1e-6,
                    std::abs(s.top.force.y()) > 0 ? std::abs(s.top.force.x() / s.top.force.y()) : 0.0,
                    engine.LayerHeight() * 1e3, rate, Duration(rate > 0 ? left / rate : -1).c_str());
    } else {
      std::snprintf(line, sizeof line,
                    "stage %d/%zu compress to %.4g MPa  step %lld  sigma_n %.4g MPa  H %.4g mm  %.3g steps/s",
                    k + 1, scene_.stages.size(), st.normal_stress * 1e-6, static_cast<long long>(s.step),
                    s.top.force.y() / area * 1e-6, engine.LayerHeight() * 1e3, rate);
    }
    if (is_tty_) std::fprintf(stderr, "\r%-150s", line);
    else std::fprintf(stderr, "%s\n", line);
    std::fflush(stderr);
  }

  const Scene& scene_;
  const RunOptions& options_;
  std::string scene_text_;
  std::unique_ptr<RunH5Writer> h5_;
  bool is_tty_ = isatty(STDERR_FILENO) != 0;
};

}  // namespace

double ShearStageSteps(const Scene& scene, const StageSpec& stage, double height) {
  return stage.strain * height / (stage.velocity * scene.dt);
}

RunSummary RunScene(const Scene& scene, const RunOptions& options) { return StageRunner(scene, options).Run(); }

std::string FormatSummary(const Scene& scene, const RunSummary& s) {
  std::ostringstream o;
  char buf[512];
  o << "== gouge run summary: " << scene.name << " (" << s.grains << " grains, kernel " << s.kernel << ")\n";
  std::snprintf(buf, sizeof buf, "%-3s %-9s %10s %9s %8s %17s %16s %9s %7s %10s\n", "#", "stage", "steps", "strain",
                "done", "mu (2nd half)", "sigma_n MPa", "H mm", "Z", "steps/s");
  o << buf;
  for (const auto& st : s.stages) {
    const bool shear = st.spec.type == StageSpec::Type::kShear;
    std::string name = shear ? "shear" : "compress";
    char what[64];
    if (shear) std::snprintf(what, sizeof what, "%.4g um/s", st.spec.velocity * 1e6);
    else std::snprintf(what, sizeof what, "%.4g MPa", st.spec.normal_stress * 1e-6);
    std::snprintf(buf, sizeof buf, "%-3d %-9s %10lld %9.3f %8s %8.4f+-%-7.4f %8.4f+-%-6.3f %9.4f %7.2f %10.4g  %s\n",
                  st.index, name.c_str(), static_cast<long long>(st.steps), st.strain_reached,
                  st.completed ? "yes" : "NO", st.mu_mean, st.mu_std, st.normal_stress_mean * 1e-6,
                  st.normal_stress_std * 1e-6, st.height_mean * 1e3, st.coordination_mean,
                  st.wall_seconds > 0 ? st.steps / st.wall_seconds : 0.0, what);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "total: %lld steps in %s, %.4g particle-steps/s, %lld neighbour-list builds\n",
                static_cast<long long>(s.steps), Duration(s.wall_seconds).c_str(), s.particle_steps_per_second,
                static_cast<long long>(s.neighbor_builds));
  o << buf;
  for (const auto& st : s.stages) {
    if (!st.completed) {
      if (st.spec.type == StageSpec::Type::kCompress) {
        std::snprintf(buf, sizeof buf,
                      "WARNING: stage %d did not settle within its max_time (rms grain speed %.3g m/s, "
                      "allowed %.3g): grains still rattle or spin-jitter; see the time-step bounds above\n",
                      st.index, st.final_rms_velocity, st.spec.settle_velocity);
        o << buf;
      } else {
        o << "WARNING: stage " << st.index << " did not reach its strain\n";
      }
    }
  }
  return o.str();
}

std::string DescribeScene(const Scene& scene) {
  std::ostringstream o;
  char buf[512];
  const StepBounds b = ComputeStepBounds(scene);
  const auto counts = GrainsPerClass(scene);
  o << "scene " << scene.name << " (" << scene.source << ")\n";
  o << "  grains: " << scene.count << " in " << counts.size() << " classes:";
  for (std::size_t k = 0; k < counts.size(); ++k) {
    std::snprintf(buf, sizeof buf, " %d x r=%.4g mm", counts[k], scene.radii[k] * 1e3);
    o << buf;
  }
  const double h = ExpectedHeight(scene);
  std::snprintf(buf, sizeof buf, "\n  d50 %.4g mm; expected packed height %.4g mm (solid fraction 0.6)\n",
                scene.d50() * 1e3, h * 1e3);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "  time step %.4g s = %.3f of the Rayleigh step %.4g s (hard limit %.2f)\n"
                "  Hertz oscillation period at 3x the mean contact force (%.3g N): %.4g s (%.1f steps)\n"
                "  Hertz collision time at the largest plate speed: %.4g s\n",
                scene.dt, scene.dt_rayleigh_fraction, b.rayleigh, kRayleighHardLimit, b.expected_force,
                b.hertz_period, b.hertz_period / scene.dt, b.hertz_duration);
  o << buf;
  if (b.rolling_spring_period > 0) {
    std::snprintf(buf, sizeof buf, "  rolling spring period %.4g s (%.1f steps)\n", b.rolling_spring_period,
                  b.rolling_spring_period / scene.dt);
    o << buf;
  }
  if (b.rolling_dashpot_limit > 0) {
    std::snprintf(buf, sizeof buf, "  rolling dashpot explicit-stability limit (checkerboard spin mode, Z = 5) %.4g s (dt is %.2f of it)\n",
                  b.rolling_dashpot_limit, scene.dt / b.rolling_dashpot_limit);
    o << buf;
    if (scene.dt > b.rolling_dashpot_limit) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: the time step exceeds the explicit rolling-dashpot limit: expect grains to "
                    "spin-jitter (rolling dashpot unstable); use time.dt < %.3g s to avoid it\n",
                    b.rolling_dashpot_limit);
      o << buf;
    }
  }
  std::snprintf(buf, sizeof buf, "  contact-stiffness number kappa = %.4g\n", b.kappa);
  o << buf;
  double total_steps = 0.0;
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    const auto& st = scene.stages[k];
    if (st.type == StageSpec::Type::kShear) {
      const double rate = st.velocity / h;
      const double inertial = rate * scene.d50() * std::sqrt(scene.material.density / st.normal_stress);
      const double steps = ShearStageSteps(scene, st, h);
      total_steps += steps;
      std::snprintf(buf, sizeof buf,
                    "  stage %zu shear %.4g um/s to strain %.3g at %.4g MPa: shear rate %.4g 1/s, inertial "
                    "number I = %.3g, %.4g steps\n",
                    k, st.velocity * 1e6, st.strain, st.normal_stress * 1e-6, rate, inertial, steps);
    } else {
      std::snprintf(buf, sizeof buf, "  stage %zu compress to %.4g MPa (settled: error < %.3g, v_rms < %.3g m/s; "
                    "at most %.4g s = %.4g steps)\n",
                    k, st.normal_stress * 1e-6, st.tolerance, st.settle_velocity, st.max_time, st.max_time / scene.dt);
    }
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "  shear steps in total: %.4g (%.4g particle-steps)\n", total_steps,
                total_steps * scene.count);
  o << buf;
  return o.str();
}

}  // namespace gouge::dem
