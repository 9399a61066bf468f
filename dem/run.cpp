#include "dem/run.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "common/constants.h"
#include "dem/implicit_dashpot.h"
#include "dem/insertion.h"
#include "dem/preflight.h"
#include "dem/replaced_run.h"
#include "dem/restart.h"
#include "dem/run_failure.h"
#include "dem/run_identity.h"
#include "dem/resume.h"
#include "common/input_error.h"
#include "dem/servo.h"
#include "dem/stop_signal.h"
#include "dem/time_step.h"
#include "dem/timeseries.h"
#include "dem/writers/run_h5.h"
#include "dem/writers/vtk_writer.h"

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

// --force moves the earlier run's outputs aside (ReplacedRun) instead of removing them.
void PrepareRunFolder(const Scene& scene, const RunOptions& o, ReplacedRun& replaced) {
  std::error_code ec;
  const fs::path dir(o.out_dir);
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError("command line", "--out", o.out_dir, "exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !o.force) {
      throw InputError("command line", "--out", o.out_dir,
                       "run folder exists and is not empty: choose another folder or pass --force to overwrite");
    }
    if (o.force && !fs::is_empty(dir, ec)) replaced.MoveAside(dir);
  }
  fs::create_directories(dir / "restart", ec);
  if (ec) throw InputError("command line", "--out", o.out_dir, "cannot create the run folder: " + ec.message());
  const fs::path probe = dir / ".gouge-write-test";
  {
    std::ofstream t(probe);
    if (!t) throw InputError("command line", "--out", o.out_dir, "run folder is not writable");
  }
  fs::remove(probe, ec);
  (void)scene;
}

// Column index of a time-series column by name (the summary reads rows as value arrays, which is
// also how they come back from timeseries.csv on resume).
constexpr std::size_t Column(std::string_view name) {
  for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) {
    if (name == kTimeseriesColumns[k]) return k;
  }
  return kTimeseriesColumns.size();
}

struct StageStats {
  std::vector<double> strain, mu, mu_plates, sigma, height, omega, coord;
  std::vector<double> flagged;  // strains of the rows the watchdog flagged
  void Add(const std::array<double, kTimeseriesColumnCount>& r) {
    strain.push_back(r[Column("strain")]);
    if (r[Column("watchdog")] != 0.0) flagged.push_back(r[Column("strain")]);
    mu.push_back(r[Column("mu")]);
    mu_plates.push_back(PlateFrictionRatio(r[Column("top_fx")], r[Column("bottom_fx")], r[Column("top_fy")],
                                           r[Column("bottom_fy")]));
    sigma.push_back(r[Column("normal_stress")]);
    height.push_back(r[Column("height")]);
    omega.push_back(r[Column("omega_rms")]);
    coord.push_back(r[Column("coordination")]);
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
  // dgamma: the scene's time-series spacing in shear stages (0: not a shear stage).
  void Fill(StageSummary& s, double dgamma) const {
    double dummy = 0.0;
    MeanStd(mu, s.mu_mean, s.mu_std);
    if (dgamma > 0.0 && strain.size() >= 2) {
      // mu's steady value exactly as gouge homogenize measures it (common/steady_value.h): the same
      // rows on the same strain grid
      s.mu_steady = RefuseFlaggedWindow(StageSteadyValue(strain, mu_plates, height, dgamma), flagged);
      s.has_mu_steady = true;
    }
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
      : scene_(scene), options_(options), dir_(options.out_dir) {}

  RunSummary Run() {
    try {
      return RunStages();
    } catch (const InputError&) {
      replaced_.Restore();
      throw;
    } catch (const std::exception& e) {
      if (!replaced_.pending()) throw;
      const bool back = replaced_.Restore();
      const std::string what = std::string(e.what()) +
                               (back ? ". The run this one was to replace (--force) is back in " + dir_.string() +
                                           " (the failed run's files were removed but failed.restart)"
                                     : ". The run this one was to replace (--force) is in " +
                                           (dir_ / ReplacedRun::kAside).string());
      if (dynamic_cast<const RunFailure*>(&e) != nullptr) throw RunFailure(what);
      throw std::runtime_error(what);
    }
  }

 private:
  RunSummary RunStages() {
    std::unique_ptr<Engine> engine = options_.resume ? Resume() : Start();
    // SIGINT / SIGTERM: the step loop sees it, flushes the outputs, writes restart/latest.restart and
    // returns (RunSummary::stop_signal)
    StopSignalScope signals(options_.handle_signals);
    RunSummary summary;
    summary.grains = scene_.count;
    summary.kernel = engine->kernel().Name();
    summary.resumed_from_step = resumed_from_step_;
    t0_ = Clock::now();
    const std::int64_t first_step = engine->state().step;
    for (std::size_t k = static_cast<std::size_t>(progress_.stage); k < scene_.stages.size() && !stopped_; ++k) {
      if (!progress_.stage_started) BeginStage(*engine, static_cast<int>(k));
      RunStage(*engine, static_cast<int>(k));
      if (stopped_) break;
      EndStage(*engine, static_cast<int>(k));
      if (options_.max_steps > 0 && engine->state().step >= options_.max_steps) break;
      if (options_.last_stage >= 0 && static_cast<int>(k) >= options_.last_stage) break;
    }
    summary.guard_rows = guard_rows_;
    summary.guard_bits = guard_bits_;
    summary.max_spin_ratio = max_spin_ratio_;
    summary.max_abs_drift = max_abs_drift_;
    summary.mass_ratio_max = mass_ratio_max_;
    summary.dashpot_contacts = dashpot_contacts_;
    summary.dashpot_fraction = dashpot_asked_ > 0.0 ? dashpot_applied_ / dashpot_asked_ : 0.0;
    summary.dashpot_solves = engine->kernel().DashpotStats();
    summary.mass_ratio_mean_max = mass_ratio_mean_max_;
    summary.mass_ratio_mean_end = mass_ratio_mean_end_;
    summary.mass_scaling_work = mass_scaling_work_;
    summary.plate_work_end = plate_work_end_;
    summary.guard_stop = guard_stop_;
    if (stopped_) {
      summary.stopped = true;
      summary.stop_signal = stop_signal_;
      summary.stop_restart = (dir_ / "restart" / "latest.restart").string();
      SaveRestart(*engine, summary.stop_restart);
    }
    summary.wall_seconds = WallSeconds();
    summary.steps = engine->state().step;
    summary.neighbor_builds = engine->state().list.builds();
    const double run_steps = static_cast<double>(engine->state().step - first_step);
    const double this_wall = Seconds(t0_, Clock::now());
    summary.particle_steps_per_second = this_wall > 0 ? run_steps * scene_.count / this_wall : 0.0;
    for (std::size_t k = 0; k < progress_.finished.size(); ++k) summary.stages.push_back(Summarise(static_cast<int>(k)));
    if (stopped_) summary.stages.push_back(Summarise(progress_.stage));
    if (h5_) {
      const auto t0 = Clock::now();
      h5_->Flush();
      h5_seconds_ += Seconds(t0, Clock::now());
    }
    summary.hdf5_seconds = h5_seconds_;
    summary.vtk_seconds = vtk_seconds_;
    WriteTextAtomically(dir_ / "summary.txt", FormatSummary(scene_, summary));
    replaced_.Discard();  // a run without restart files that ended (a --max-steps cut) has started too
    return summary;
  }

  // The grains are inserted and the engine initialised (cell grid, first force pass) before the run
  // folder is touched: a scene that cannot start leaves the folder as it was.
  std::unique_ptr<Engine> Start() {
    CheckRunnable(scene_);
    InsertedLayer layer = InsertGrains(scene_);
    auto engine = std::make_unique<Engine>(scene_, std::move(layer.grains), layer.bottom_base_y, layer.top_base_y);
    CheckInitialForces(*engine);
    PrepareRunFolder(scene_, options_, replaced_);
    scene_text_ = ResolvedSceneToml(scene_);
    WriteTextAtomically(dir_ / "scene.toml", scene_text_);
    progress_.run_id = NewRunId();
    WriteTextAtomically(dir_ / kRunIdFile, RunIdText(progress_.run_id) + "\n");
    ts_ = std::make_unique<TimeseriesWriter>((dir_ / "timeseries.csv").string(), false);
    if (scene_.output_hdf5) h5_ = std::make_unique<RunH5Writer>(dir_.string(), scene_text_, options_.command_line, false, progress_.run_id);
    if (scene_.output_vtk) vtk_ = std::make_unique<VtkRunWriter>(dir_.string(), scene_.radii, false, 0.0, scene_.vtk_data_mode);
    progress_.scene_hash = HashText(scene_text_);
    rows_.resize(scene_.stages.size());
    return engine;
  }

  // The run folder is cut back to the restart's step: time-series rows (CSV and run.h5), snapshots
  // and VTK files of later steps are removed, then the run goes on from the restart exactly.
  std::unique_ptr<Engine> Resume() {
    std::ifstream in(dir_ / "scene.toml", std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    scene_text_ = text.str();
    const std::string restart = ChooseRestart(dir_.string());
    EngineState state;
    ReadRestart(restart, HashText(scene_text_), state, progress_);
    {
      // the restart must be this folder's own: one copied from another run of the same scene would
      // continue a time series it does not belong to
      std::ifstream id_in(dir_ / kRunIdFile);
      std::string id;
      id_in >> id;
      if (id != RunIdText(progress_.run_id)) {
        throw InputError(restart, "--resume", dir_.string(),
                         "the restart file belongs to run " + RunIdText(progress_.run_id) + " but this folder holds run " +
                             (id.empty() ? std::string("(no ") + kRunIdFile + ")" : id) +
                             ": it was copied from another run folder; put back this folder's own restart files, or "
                             "start afresh with --force");
      }
    }
    if (progress_.stage >= static_cast<int>(scene_.stages.size())) {
      throw InputError(restart, "--resume", dir_.string(),
                       "the run is complete (its last stage ended at step " + std::to_string(state.step) +
                           "): nothing to resume");
    }
    if (options_.max_steps > 0 && options_.max_steps <= state.step) {
      throw InputError("command line", "--max-steps", std::to_string(options_.max_steps),
                       restart + " is at step " + std::to_string(state.step) + ": allowed more than that, or none");
    }
    resumed_from_step_ = state.step;
    progress_wall_before_ = progress_.wall_seconds;
    stage_wall_before_ = progress_.stage_wall_seconds;
    const auto rows = TruncateTimeseriesCsv((dir_ / "timeseries.csv").string(), state.step);
    rows_.resize(scene_.stages.size());
    for (const auto& r : rows) {
      const auto stage = static_cast<std::size_t>(r[2]);
      if (stage < rows_.size()) rows_[stage].Add(r);
    }
    ts_ = std::make_unique<TimeseriesWriter>((dir_ / "timeseries.csv").string(), true);
    if (scene_.output_hdf5) {
      h5_ = std::make_unique<RunH5Writer>(dir_.string(), scene_text_, options_.command_line, true, progress_.run_id);
      h5_->TruncateAfterStep(state.step);
      if (h5_->rows() != rows.size()) {
        throw std::runtime_error("run.h5 holds " + std::to_string(h5_->rows()) + " time-series rows up to step " +
                                 std::to_string(state.step) + " but timeseries.csv " + std::to_string(rows.size()) +
                                 ": the run folder was changed by hand; cannot resume it consistently");
      }
    }
    if (scene_.output_vtk) vtk_ = std::make_unique<VtkRunWriter>(dir_.string(), scene_.radii, true, state.time, scene_.vtk_data_mode);
    std::fprintf(stderr, "resuming %s from %s (step %lld, stage %d)\n", dir_.c_str(), restart.c_str(),
                 static_cast<long long>(state.step), progress_.stage);
    return std::make_unique<Engine>(scene_, std::move(state));
  }

  void BeginStage(Engine& engine, int k) {
    const StageSpec& st = scene_.stages[k];
    EngineState& s = engine.state();
    const bool shear = st.type == StageSpec::Type::kShear;
    RunProgress& p = progress_;
    p.stage = k;
    p.stage_started = true;
    p.stage_start_step = s.step;
    p.stage_strain = 0.0;
    p.next_output = shear ? scene_.timeseries_strain : static_cast<double>(scene_.compress_output_steps);
    p.next_snapshot = scene_.snapshot_strain;
    p.next_vtk = scene_.vtk_strain;
    for (int d = 0; d < 3; ++d) p.top_sum[d] = p.bottom_sum[d] = 0.0;
    p.sum_steps = 0;
    p.settle_count = 0;
    p.final_rms_velocity = 0.0;
    stage_wall_before_ = 0.0;
    if (!shear) s.servo_integral = 0.0;  // a new compression target: forget the learnt dilation rate
    s.bottom.velocity = Eigen::Vector3d(shear ? st.velocity : 0.0, 0.0, 0.0);
  }

  void EndStage(Engine& engine, int k) {
    const StageSpec& st = scene_.stages[k];
    const EngineState& s = engine.state();
    FinishedStage f;
    f.steps = s.step - progress_.stage_start_step;
    f.strain_reached = progress_.stage_strain;
    f.wall_seconds = StageWallSeconds();
    f.final_rms_velocity = progress_.final_rms_velocity;
    f.completed = st.type == StageSpec::Type::kShear ? progress_.stage_strain >= st.strain - 1e-9 : stage_settled_;
    progress_.finished.push_back(f);
    progress_.stage = k + 1;
    progress_.stage_started = false;
    SaveRestart(engine, (dir_ / "restart" / ("stage_" + std::to_string(k) + ".restart")).string());
  }

  // run.h5 first, so that run.h5 always holds every row up to the newest restart file
  void SaveRestart(const Engine& engine, const std::string& path) {
    if (h5_) {
      const auto t0 = Clock::now();
      h5_->Flush();
      h5_seconds_ += Seconds(t0, Clock::now());
    }
    progress_.wall_seconds = WallSeconds();
    progress_.stage_wall_seconds = progress_.stage_started ? StageWallSeconds() : 0.0;
    WriteRestart(path, engine.state(), progress_);
    replaced_.Discard();  // the new run has started: the one it replaces (--force) goes
  }

  double WallSeconds() const { return progress_wall_before_ + Seconds(t0_, Clock::now()); }
  double StageWallSeconds() const { return stage_wall_before_ + Seconds(stage_t0_, Clock::now()); }

  void RunStage(Engine& engine, int k) {
    const StageSpec& st = scene_.stages[k];
    EngineState& s = engine.state();
    RunProgress& p = progress_;
    const double area = scene_.lx * scene_.lz;
    Servo servo(scene_.servo_gain, scene_.servo_max_velocity, scene_.servo_integral_time, scene_.dt);
    servo.set_target(st.normal_stress * area);
    const bool shear = st.type == StageSpec::Type::kShear;
    servo.set_approach(!shear);

    stage_t0_ = Clock::now();
    stage_settled_ = false;
    auto last_progress = stage_t0_;
    const std::int64_t start_step = p.stage_start_step;
    const std::int64_t steps_before = s.step - start_step;
    const double expected_steps =
        shear ? static_cast<double>(steps_before) + ShearStageSteps(scene_, st, engine.LayerHeight()) *
                                                        (1.0 - p.stage_strain / st.strain)
              : 0.0;
    const double max_steps_stage = shear ? 0.0 : st.max_time / scene_.dt;
    const bool snapshots_on = h5_ != nullptr || vtk_ != nullptr;
    ContactSnapshot contacts;

    // the coming step: its strain increment, and whether it writes anything
    struct Plan {
      double dgamma = 0.0;
      std::int64_t stage_steps = 0;
      bool last = false, output = false, h5_due = false, vtk_due = false, record_contacts = false;
      bool Plain() const { return !output && !record_contacts; }  // a last step is an output step
    };
    auto plan_step = [&] {
      Plan n;
      const double height = engine.LayerHeight();
      n.dgamma = shear ? st.velocity * scene_.dt / height : 0.0;
      n.stage_steps = s.step - start_step + 1;
      const double strain_after = p.stage_strain + n.dgamma;
      n.last = shear ? strain_after >= st.strain - 1e-12 : false;
      n.output = shear ? (strain_after >= p.next_output - 1e-12 || n.last)
                       : n.stage_steps >= static_cast<std::int64_t>(p.next_output);
      // shear: HDF5 snapshots every snapshot_strain, VTK every vtk_strain; compress: the contacts of
      // every output step are kept and the last one is written when the stage has settled
      n.h5_due = h5_ && shear && scene_.snapshot_strain > 0.0 && (strain_after >= p.next_snapshot - 1e-12 || n.last);
      n.vtk_due = vtk_ && shear && (strain_after >= p.next_vtk - 1e-12 || n.last);
      n.record_contacts = n.h5_due || n.vtk_due || (!shear && n.output && snapshots_on);
      return n;
    };
    // after each step: the servo, the plates' force sums of the coming row, the strain (the plates'
    // forces only: StepPlain calls it while other threads may still be kicking their grains)
    auto after_step = [&](const Plan& n) {
      s.top.velocity.y() = servo.Velocity(s.top.force.y(), s.servo_integral);
      for (int d = 0; d < 3; ++d) {
        p.top_sum[d] += s.top.force[d];
        p.bottom_sum[d] += s.bottom.force[d];
      }
      ++p.sum_steps;
      p.stage_strain += n.dgamma;
      p.strain += n.dgamma;
    };
    // the end of the loop's work after a step, each asked there and by tail_due
    auto cut_due = [&] {
      return options_.max_shear_stage_steps > 0 && shear && s.step - start_step >= options_.max_shear_stage_steps;
    };
    auto stop_due = [&] { return StopSignal() != 0 || (options_.max_steps > 0 && s.step >= options_.max_steps); };
    auto restart_due = [&] { return scene_.restart_every_steps > 0 && s.step % scene_.restart_every_steps == 0; };
    auto progress_due = [&](Clock::time_point clock) {
      return options_.progress && Seconds(last_progress, clock) >= scene_.progress_seconds;
    };
    // whether the end of the loop below has anything to do after this step (a plain run stops there)
    auto tail_due = [&] { return cut_due() || stop_due() || restart_due() || progress_due(Clock::now()); };

    while (true) {
      Plan now = plan_step();
      bool done = false;
      if (now.Plain()) {
        // steps that write nothing, as many as come before the next that does or the end of the loop
        // has work (on threads, in one parallel region: Engine::StepPlain)
        engine.StepPlain([&] {
          after_step(now);
          if (tail_due()) return false;
          now = plan_step();
          return now.Plain();
        });
      } else {
        StepRecord record;
        if (now.record_contacts) {
          contacts = ContactSnapshot{};
          record.contacts = &contacts;
        }
        engine.Step(&record);
        after_step(now);
        done = now.last;
        if (now.h5_due || now.vtk_due) {
          WriteSnapshot(engine, k, std::move(contacts), now.h5_due, now.vtk_due);
          while (now.h5_due && p.next_snapshot <= p.stage_strain + 1e-12) p.next_snapshot += scene_.snapshot_strain;
          while (now.vtk_due && p.next_vtk <= p.stage_strain + 1e-12) p.next_vtk += scene_.vtk_strain;
        }
        if (now.output) {
          const Eigen::Vector3d top = Eigen::Vector3d(p.top_sum[0], p.top_sum[1], p.top_sum[2]) / p.sum_steps;
          const Eigen::Vector3d bottom = Eigen::Vector3d(p.bottom_sum[0], p.bottom_sum[1], p.bottom_sum[2]) / p.sum_steps;
          const double rate = shear ? st.velocity / engine.LayerHeight() : 0.0;
          const TimeseriesRow row = MakeRow(engine, record, top, bottom, p, servo.target(), k, rate);
          dashpot_asked_ += record.dashpot_asked;
          dashpot_applied_ += record.dashpot_applied;
          dashpot_contacts_ += record.dashpot_contacts;
          ts_->Write(row);
          if (h5_) {
            const auto t0 = Clock::now();
            h5_->AppendTimeseries(row);
            h5_seconds_ += Seconds(t0, Clock::now());
          }
          rows_[k].Add(RowValues(row));
          for (int d = 0; d < 3; ++d) p.top_sum[d] = p.bottom_sum[d] = 0.0;
          p.sum_steps = 0;
          CheckFinite(engine, row);
          NoteMassAdded(engine);
          if (Watch(row, k)) {  // guards.stop_on_guard: stop like --max-steps (restart, then return)
            stopped_ = true;
            stage_steps_now_ = s.step - start_step;
            break;
          }
          last_finite_ = s;
          if (shear) {
            while (p.next_output <= p.stage_strain + 1e-12) p.next_output += scene_.timeseries_strain;
          } else {
            p.next_output += static_cast<double>(scene_.compress_output_steps);
            done = CompressRowSettles(engine, row, st, static_cast<double>(now.stage_steps) >= max_steps_stage);
          }
        }
      }
      if (cut_due()) done = true;
      if (done) {
        if (!shear && snapshots_on) WriteSnapshot(engine, k, std::move(contacts), h5_ != nullptr, vtk_ != nullptr);
        break;
      }
      // a stop inside a stage: the caller writes restart/latest.restart and the run can be resumed
      if (stop_due()) {
        stopped_ = true;
        stop_signal_ = StopSignal();
        stage_steps_now_ = s.step - start_step;
        break;
      }
      if (restart_due()) SaveRestart(engine, (dir_ / "restart" / "latest.restart").string());
      const auto clock = Clock::now();
      if (progress_due(clock)) {
        last_progress = clock;
        PrintProgress(engine, st, k, p, s.step - start_step, expected_steps, Seconds(stage_t0_, clock),
                      s.step - start_step - steps_before);
      }
    }
    if (options_.progress && is_tty_) std::fprintf(stderr, "\n");
  }

  // Compress stages end when settled: the last kSettleRows rows all within the stress tolerance,
  // the grains' rms speed below settle_velocity and the height steady to 1e-4 over those rows; or
  // at max_time (not completed).
  bool CompressRowSettles(const Engine& engine, const TimeseriesRow& row, const StageSpec& st, bool out_of_time) {
    RunProgress& p = progress_;
    constexpr int kRows = RunProgress::kSettleRows;
    const double v_rms = std::sqrt(2.0 * row.ke_translational / TotalMass(engine));
    if (p.settle_count >= kRows) {
      std::copy(p.settle_errors + 1, p.settle_errors + kRows, p.settle_errors);
      std::copy(p.settle_heights + 1, p.settle_heights + kRows, p.settle_heights);
    }
    const int slot = std::min(p.settle_count, kRows - 1);
    p.settle_errors[slot] = std::abs(row.servo_error);
    p.settle_heights[slot] = row.height;
    ++p.settle_count;
    bool settled = p.settle_count >= kRows && v_rms < st.settle_velocity;
    for (int i = 0; settled && i < kRows; ++i) {
      settled = p.settle_errors[i] < st.tolerance && std::abs(p.settle_heights[i] - row.height) < 1e-4 * row.height;
    }
    p.final_rms_velocity = v_rms;
    stage_settled_ = settled;
    return settled || out_of_time;
  }

  void WriteSnapshot(const Engine& engine, int k, ContactSnapshot contacts, bool h5, bool vtk) {
    const auto t0 = Clock::now();
    const Snapshot snap = engine.MakeSnapshot(k, progress_.strain, std::move(contacts));
    const auto t1 = Clock::now();
    if (h5 && h5_) h5_->WriteSnapshot(snap);
    const auto t2 = Clock::now();
    if (vtk && vtk_) {
      const EngineState& s = engine.state();
      vtk_->Write(snap, PlateView{&engine.bottom_surface(), s.bottom}, PlateView{&engine.top_surface(), s.top});
    }
    const auto t3 = Clock::now();
    // the copy into the snapshot is shared: charged to each kind in proportion, half each if both
    const double copy = Seconds(t0, t1) / ((h5 && h5_ ? 1 : 0) + (vtk && vtk_ ? 1 : 0));
    if (h5 && h5_) h5_seconds_ += copy + Seconds(t1, t2);
    if (vtk && vtk_) vtk_seconds_ += copy + Seconds(t2, t3);
  }

  StageSummary Summarise(int k) const {
    StageSummary out;
    out.index = k;
    out.spec = scene_.stages[k];
    if (k < static_cast<int>(progress_.finished.size())) {
      const FinishedStage& f = progress_.finished[k];
      out.steps = f.steps;
      out.strain_reached = f.strain_reached;
      out.wall_seconds = f.wall_seconds;
      out.final_rms_velocity = f.final_rms_velocity;
      out.completed = f.completed != 0;
    } else {
      out.steps = stage_steps_now_;
      out.strain_reached = progress_.stage_strain;
      out.wall_seconds = StageWallSeconds();
      out.final_rms_velocity = progress_.final_rms_velocity;
      out.completed = false;
    }
    out.sim_time = static_cast<double>(out.steps) * scene_.dt;
    if (static_cast<std::size_t>(k) < rows_.size()) {
      rows_[k].Fill(out, out.spec.type == StageSpec::Type::kShear ? scene_.timeseries_strain : 0.0);
    }
    return out;
  }

  static double TotalMass(const Engine& e) {
    double m = 0.0;
    for (double x : e.state().particles.m) m += x;
    return m;
  }

  TimeseriesRow MakeRow(const Engine& engine, const StepRecord& rec, const Eigen::Vector3d& top,
                        const Eigen::Vector3d& bottom, const RunProgress& progress, double target, int k,
                        double shear_rate) const {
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
    double wz = 0.0, wz_abs = 0.0, wabs = 0.0, w2 = 0.0;
    for (int i = 0; i < p.size(); ++i) {
      wz += p.w(2, i);
      wz_abs += std::abs(p.w(2, i));
      wabs += p.w.col(i).norm();
      w2 += p.w.col(i).squaredNorm();
    }
    const double n = std::max(1, p.size());
    r.omega_z_mean = wz / n;
    r.omega_z_abs_mean = wz_abs / n;
    r.omega_abs_mean = wabs / n;
    r.omega_rms = std::sqrt(w2 / n);
    const int contacts = rec.particle_contacts + rec.plate_contacts;
    r.coordination = (2.0 * rec.particle_contacts + rec.plate_contacts) / n;
    r.pair_coordination = 2.0 * rec.particle_contacts / n;
    r.sliding_fraction = contacts > 0 ? static_cast<double>(rec.sliding) / contacts : 0.0;
    r.rolling_fraction = contacts > 0 ? static_cast<double>(rec.rolling_at_cap) / contacts : 0.0;
    r.plate_work = s.plate_work;
    r.elastic_energy = rec.elastic_energy;
    r.dissipated_sliding = s.dissipation.sliding;
    r.dissipated_rolling_plastic = s.dissipation.rolling_plastic;
    r.dissipated_rolling_viscous = s.dissipation.rolling_viscous;
    r.dissipated_normal_viscous = s.dissipation.normal_viscous;
    r.dissipated_tangential_viscous = s.dissipation.tangential_viscous;
    double held = r.ke_translational + r.ke_rotational + r.elastic_energy + s.dissipation.Total();
    // stable translation: the kinetic energy the scaled velocity update moves beyond 1/2 m v^2 (engine.h)
    if (scene_.translation_scheme == TranslationScheme::kStable) held += s.mass_scaling_work;
    r.energy_residual = s.plate_work - held;
    const double scale = std::max(std::abs(s.plate_work), held);
    r.energy_residual_rel = scale > 0 ? r.energy_residual / scale : 0.0;
    r.neighbor_builds = s.list.builds();
    // watchdog: the grains' surface speed from spin against the translational speed scale (the rms
    // grain speed, or the shear rate times r50 if larger); runaway spin (spin jitter) has no
    // translational counterpart, so the ratio grows without bound while healthy layers stay near 1
    const double v_rms = std::sqrt(2.0 * r.ke_translational / std::max(TotalMass(engine), 1e-300));
    const double r50 = 0.5 * scene_.d50();
    const double ref = std::max(v_rms, shear_rate * r50);
    r.spin_ratio = ref > 0.0 ? r.omega_rms * r50 / ref : 0.0;
    const Guards& gd = scene_.guards;
    if (std::abs(r.energy_residual_rel) > gd.max_energy_drift) r.watchdog |= kGuardEnergyDrift;
    if (r.spin_ratio > gd.max_spin_ratio) r.watchdog |= kGuardSpin;
    if (!std::isfinite(held) || !std::isfinite(r.top_fy) || !std::isfinite(r.spin_ratio)) r.watchdog |= kGuardNonFinite;
    return r;
  }

  // time.translation = "stable": the mass the velocity update adds at this row (for the summary)
  void NoteMassAdded(const Engine& engine) {
    if (scene_.translation_scheme != TranslationScheme::kStable) return;
    const EngineState& s = engine.state();
    const Particles& p = s.particles;
    if (s.inv_mass_eff.size() != static_cast<std::size_t>(p.size())) return;
    double m = 0.0, m_eff = 0.0;
    for (int i = 0; i < p.size(); ++i) {
      const double me = 1.0 / s.inv_mass_eff[i];
      mass_ratio_max_ = std::max(mass_ratio_max_, me * p.inv_m[i]);
      m += p.m[i];
      m_eff += me;
    }
    mass_ratio_mean_end_ = m > 0.0 ? m_eff / m : 1.0;
    mass_ratio_mean_max_ = std::max(mass_ratio_mean_max_, mass_ratio_mean_end_);
    mass_scaling_work_ = s.mass_scaling_work;
    plate_work_end_ = s.plate_work;
  }

  // Logs the first row of each stage that raises a flag (and each new kind), counts flagged rows;
  // returns true if the scene asks to stop on it (the message is then in guard_stop_).
  bool Watch(const TimeseriesRow& row, int k) {
    max_spin_ratio_ = std::max(max_spin_ratio_, row.spin_ratio);
    max_abs_drift_ = std::max(max_abs_drift_, std::abs(row.energy_residual_rel));
    if (row.watchdog == 0) return false;
    ++guard_rows_;
    guard_bits_ |= row.watchdog;
    if (k != guard_stage_) {
      guard_stage_ = k;
      guard_logged_ = 0;
    }
    const std::string what = GuardMessage(row);
    if ((row.watchdog & ~guard_logged_) != 0) {
      guard_logged_ |= row.watchdog;
      std::fprintf(stderr, "%sgouge: watchdog: step %lld (stage %d): %s%s\n", is_tty_ && options_.progress ? "\n" : "",
                   static_cast<long long>(row.step), k, what.c_str(),
                   scene_.guards.stop_on_guard ? "" : " [flagged, run continues; guards.stop_on_guard = true stops it]");
    }
    if (!scene_.guards.stop_on_guard) return false;
    guard_stop_ = "step " + std::to_string(row.step) + " (stage " + std::to_string(k) + "): " + what;
    return true;
  }

  std::string GuardMessage(const TimeseriesRow& row) const {
    const Guards& gd = scene_.guards;
    std::string m;
    char buf[800];
    if (row.watchdog & kGuardEnergyDrift) {
      std::snprintf(buf, sizeof buf,
                    "energy ledger drift |energy_residual_rel| = %.3g exceeds guards.max_energy_drift = %.3g "
                    "(plate work no longer matches kinetic + elastic + dissipated energy%s: the step is inaccurate "
                    "or unstable); lower time.dt%s%s%s, or raise guards.max_energy_drift",
                    std::abs(row.energy_residual_rel), gd.max_energy_drift,
                    scene_.translation_scheme == TranslationScheme::kStable ? " + mass-scaling work" : "",
                    scene_.effects.rolling_damping && scene_.rolling_dashpot_scheme == RollingDashpotScheme::kExplicit
                        ? " or set time.rolling_dashpot = \"implicit\""
                        : "",
                    scene_.effects.tangential_friction && scene_.rotation_scheme == RotationScheme::kExplicit
                        ? " or set time.rotation = \"stable\""
                        : "",
                    scene_.effects.tangential_friction && scene_.translation_scheme == TranslationScheme::kExplicit
                        ? " or set time.translation = \"stable\" (with time.rotation = \"stable\")"
                        : "");
      m += buf;
    }
    if (row.watchdog & kGuardSpin) {
      std::snprintf(buf, sizeof buf,
                    "%sgrains spin too fast: spin_ratio = %.3g (omega_rms r50 over the translational speed scale) "
                    "exceeds guards.max_spin_ratio = %.3g (spin jitter, typically the explicit rolling dashpot "
                    "above its step limit, see gouge check); %slower time.dt, or raise guards.max_spin_ratio",
                    m.empty() ? "" : "; ", row.spin_ratio, gd.max_spin_ratio,
                    scene_.effects.rolling_damping && scene_.rolling_dashpot_scheme == RollingDashpotScheme::kExplicit
                        ? "set time.rolling_dashpot = \"implicit\", "
                        : "");
      m += buf;
    }
    if (row.watchdog & kGuardNonFinite) m += std::string(m.empty() ? "" : "; ") + "the state is non-finite";
    return m;
  }

  void CheckFinite(const Engine& engine, const TimeseriesRow& row) const {
    const EngineState& s = engine.state();
    // the watchdog's non-finite flag (energy budget, plate force, spin ratio) is part of the test: a
    // non-finite state always stops, whatever guards.stop_on_guard says
    const bool finite = std::isfinite(row.ke_translational) && std::isfinite(row.ke_rotational) &&
                        std::isfinite(row.top_fy) && std::isfinite(row.height) && std::isfinite(row.elastic_energy) &&
                        (row.watchdog & kGuardNonFinite) == 0;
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
      p.run_id = progress_.run_id;
      // the last output state that was still finite, if there is one (for inspection; resume
      // never picks failed.restart)
      const bool have_finite = last_finite_.has_value();
      WriteRestart(path.string(), have_finite ? *last_finite_ : s, p);
      std::ostringstream msg;
      msg << "step " << s.step << ": ";
      if (!finite) msg << "the state turned non-finite (energy or plate force is NaN/inf)";
      else msg << "grain " << s.particles.id[escaped] << " left the gap between the plates";
      msg << ". The time step (" << scene_.dt << " s, " << scene_.dt_rayleigh_fraction
          << " of the Rayleigh step) is probably too large for this pressure and stiffness, or the servo "
             "too fast; lower time.dt / servo.gain"
          << (scene_.effects.rolling_damping && scene_.rolling_dashpot_scheme == RollingDashpotScheme::kExplicit
                  ? ", or set time.rolling_dashpot = \"implicit\""
                  : "")
          << (scene_.effects.tangential_friction && scene_.rotation_scheme == RotationScheme::kExplicit
                  ? ", or set time.rotation = \"stable\""
                  : "")
          << (scene_.effects.tangential_friction && scene_.translation_scheme == TranslationScheme::kExplicit
                  ? ", or set time.translation = \"stable\" (with time.rotation = \"stable\")"
                  : "")
          << ". "
          << (have_finite ? "State of step " + std::to_string(last_finite_->step) + " (the last good output row)"
                          : std::string("State"))
          << " saved in " << path.string();
      throw RunFailure(msg.str());
    }
  }

  // stage_steps: steps of the stage so far; steps_here: of those, the ones run by this process
  void PrintProgress(const Engine& engine, const StageSpec& st, int k, const RunProgress& progress,
                     std::int64_t stage_steps, double expected_steps, double wall, std::int64_t steps_here) const {
    const EngineState& s = engine.state();
    const double rate = wall > 0 ? steps_here / wall : 0.0;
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
  fs::path dir_;
  ReplacedRun replaced_;  // --force: the earlier run, until this one has written a restart file
  std::string scene_text_;
  RunProgress progress_;
  std::vector<StageStats> rows_;  // output rows of each stage, for the summary
  std::unique_ptr<TimeseriesWriter> ts_;
  std::unique_ptr<RunH5Writer> h5_;
  std::unique_ptr<VtkRunWriter> vtk_;
  Clock::time_point t0_, stage_t0_;
  double progress_wall_before_ = 0.0;  // wall seconds of the run before this process (resume)
  double stage_wall_before_ = 0.0;     // same, of the current stage
  std::int64_t stage_steps_now_ = 0;   // steps of the current stage when the run stopped
  std::int64_t resumed_from_step_ = -1;
  double h5_seconds_ = 0.0, vtk_seconds_ = 0.0;  // wall time in the writers
  bool stage_settled_ = false;
  bool stopped_ = false;
  // watchdog
  std::optional<EngineState> last_finite_;  // state at the last output row that passed CheckFinite
  int guard_rows_ = 0, guard_bits_ = 0;
  int guard_stage_ = -1, guard_logged_ = 0;  // flags already logged in the current stage
  double max_spin_ratio_ = 0.0, max_abs_drift_ = 0.0;
  double mass_ratio_max_ = 0.0, mass_ratio_mean_max_ = 0.0, mass_ratio_mean_end_ = 0.0;  // stable translation
  // the rolling dashpots of the output rows: sums of C_r and of the coefficient the scheme applied
  double dashpot_asked_ = 0.0, dashpot_applied_ = 0.0;
  std::int64_t dashpot_contacts_ = 0;
  double mass_scaling_work_ = 0.0, plate_work_end_ = 0.0;
  std::string guard_stop_;
  int stop_signal_ = 0;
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
                "done", "mu_ss +- 1 sigma", "sigma_n MPa", "H mm", "Z", "steps/s");
  o << buf;
  for (const auto& st : s.stages) {
    const bool shear = st.spec.type == StageSpec::Type::kShear;
    std::string name = shear ? "shear" : "compress";
    char what[64];
    if (shear) std::snprintf(what, sizeof what, "%.4g um/s", st.spec.velocity * 1e6);
    else std::snprintf(what, sizeof what, "%.4g MPa", st.spec.normal_stress * 1e-6);
    // mu: the steady value (shear stages); compress stages and unsteady shear stages give the mean
    // over the second half of their rows with its spread, marked so
    char mu_col[48];
    if (st.has_mu_steady && st.mu_steady.steady) {
      std::snprintf(mu_col, sizeof mu_col, "%8.4f+-%-7.4f", st.mu_steady.mean, st.mu_steady.standard_error);
    } else if (st.has_mu_steady) {
      std::snprintf(mu_col, sizeof mu_col, "%8.4f not steady", st.mu_steady.mean);
    } else {
      std::snprintf(mu_col, sizeof mu_col, "%8.4f sd %-7.4f", st.mu_mean, st.mu_std);
    }
    std::snprintf(buf, sizeof buf, "%-3d %-9s %10lld %9.3f %8s %17s %8.4f+-%-6.3f %9.4f %7.2f %10.4g  %s\n",
                  st.index, name.c_str(), static_cast<long long>(st.steps), st.strain_reached,
                  st.completed ? "yes" : "NO", mu_col, st.normal_stress_mean * 1e-6,
                  st.normal_stress_std * 1e-6, st.height_mean * 1e3, st.coordination_mean,
                  st.wall_seconds > 0 ? st.steps / st.wall_seconds : 0.0, what);
    o << buf;
  }
  for (const auto& st : s.stages) {
    if (st.has_mu_steady) o << "  stage " << st.index << " mu_ss: " << st.mu_steady.Text() << "\n";
  }
  std::snprintf(buf, sizeof buf, "total: %lld steps in %s, %.4g particle-steps/s, %lld neighbour-list builds\n",
                static_cast<long long>(s.steps), Duration(s.wall_seconds).c_str(), s.particle_steps_per_second,
                static_cast<long long>(s.neighbor_builds));
  o << buf;
  if (s.hdf5_seconds > 0 || s.vtk_seconds > 0) {
    const double wall = s.wall_seconds > 0 ? s.wall_seconds : 1.0;
    std::snprintf(buf, sizeof buf, "output: run.h5 %.3f s (%.2f %%), vtk %.3f s (%.2f %%) of the wall time\n",
                  s.hdf5_seconds, 100.0 * s.hdf5_seconds / wall, s.vtk_seconds, 100.0 * s.vtk_seconds / wall);
    o << buf;
  }
  if (s.guard_rows > 0) {
    std::snprintf(buf, sizeof buf,
                  "WARNING: watchdog flagged %d time-series rows (%s%s); largest spin_ratio %.3g, largest "
                  "|energy_residual_rel| %.3g (column watchdog; docs/theory/time-integration.md)\n",
                  s.guard_rows, s.guard_bits & kGuardEnergyDrift ? "ledger drift " : "",
                  s.guard_bits & kGuardSpin ? "spin ratio" : "", s.max_spin_ratio, s.max_abs_drift);
  } else {
    std::snprintf(buf, sizeof buf, "watchdog: no flags (largest spin_ratio %.3g, largest |energy_residual_rel| %.3g)\n",
                  s.max_spin_ratio, s.max_abs_drift);
  }
  o << buf;
  if (!s.guard_stop.empty()) o << "STOPPED by the watchdog at " << s.guard_stop << "\n";
  if (s.dashpot_contacts > 0) {
    std::snprintf(buf, sizeof buf,
                  "rolling dashpot (%s scheme): damping applied C_eff / C_r = %.4f over %lld dashpot contacts of "
                  "the output rows, eta_eff = %.4g for eta_r = %.4g\n",
                  RollingDashpotSchemeName(scene.rolling_dashpot_scheme), s.dashpot_fraction,
                  static_cast<long long>(s.dashpot_contacts), s.dashpot_fraction * scene.material.rolling_damping,
                  scene.material.rolling_damping);
    o << buf;
  }
  if (s.dashpot_solves.solves > 0) {
    const DashpotSolveStats& d = s.dashpot_solves;
    std::snprintf(buf, sizeof buf,
                  "implicit rolling dashpot: %lld spin solves, %.3g active dashpots and %.3g conjugate-gradient "
                  "iterations per solve (at most %d; %lld stopped at the cap of %d)\n",
                  static_cast<long long>(d.solves), static_cast<double>(d.contacts) / d.solves,
                  static_cast<double>(d.iterations) / d.solves, d.max_iterations,
                  static_cast<long long>(d.unconverged), kDashpotMaxIterations);
    o << buf;
  }
  if (s.mass_ratio_max > 0.0) {
    std::snprintf(buf, sizeof buf,
                  "stable translation (per-grain density scaling): largest m_eff / m %.3g, mass-weighted mean "
                  "m_eff / m %.3g at the end (largest %.3g); mass-scaling work (kinetic energy of the scaled "
                  "update beyond 1/2 m v^2, booked in the ledger) %.3g J, against %.3g J of plate work\n",
                  s.mass_ratio_max, s.mass_ratio_mean_end, s.mass_ratio_mean_max, s.mass_scaling_work,
                  s.plate_work_end);
    o << buf;
  }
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
  const double h = PackedHeight(scene);
  std::snprintf(buf, sizeof buf, "\n  d50 %.4g mm; expected packed height %.4g mm (solid fraction %.2g)\n",
                scene.d50() * 1e3, h * 1e3, kPackedSolidFraction);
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
  if (b.tangential_spin_limit > 0 && b.rotation_stable) {
    std::snprintf(buf, sizeof buf,
                  "  tangential-spring spin mode: stable rotation (time.rotation = \"stable\"), step limit: none "
                  "(the explicit update's would be %.4g s, dt is %.2f of it)\n",
                  b.tangential_spin_limit, scene.dt / b.tangential_spin_limit);
    o << buf;
  } else if (b.tangential_spin_limit > 0) {
    std::snprintf(buf, sizeof buf, "  tangential-spring spin limit (same-sense spin mode, Z = 5) %.4g s (dt is %.2f of it)\n",
                  b.tangential_spin_limit, scene.dt / b.tangential_spin_limit);
    o << buf;
    if (scene.dt > b.tangential_spin_limit) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: the time step exceeds the tangential-spring spin limit: the contact springs may "
                    "oscillate unstably (energy ledger drift, grains leaving the gap; measured onset near 1.3x this "
                    "estimate; no dashpot option helps); use time.dt < %.3g s (%.2f of the Rayleigh step) or "
                    "time.rotation = \"stable\"\n",
                    b.tangential_spin_limit, b.tangential_spin_limit / b.rayleigh);
      o << buf;
    }
  }
  if (b.translational_limit > 0 && b.translation_stable) {
    std::snprintf(buf, sizeof buf,
                  "  translational contact modes: stable translation (time.translation = \"stable\"), step limit: "
                  "none (the explicit update's would be %.4g s within the stable rotation, dt is %.2f of it); "
                  "mass added: m_eff / m = %.3g for a small grain with Z = 5 contacts at 3x the mean force "
                  "(per-grain density scaling: the run summary gives the measured figures)\n",
                  b.translational_limit, scene.dt / b.translational_limit, b.expected_mass_ratio);
    o << buf;
  } else if (b.translational_limit > 0) {
    std::snprintf(buf, sizeof buf,
                  "  translational contact modes (checkerboard, Z = 5)%s: limit %.4g s (dt is %.2f of it)\n",
                  b.rotation_stable ? ", the bound the stable rotation leaves" : "", b.translational_limit,
                  scene.dt / b.translational_limit);
    o << buf;
    if (scene.dt > b.translational_limit) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: the time step exceeds the translational contact-mode estimate (an upper bound of "
                    "the fastest mode for Z = 5; loose packings run above it): watch the energy ledger; use "
                    "time.dt < %.3g s (%.2f of the Rayleigh step) to be sure%s\n",
                    b.translational_limit, b.translational_limit / b.rayleigh,
                    b.rotation_stable ? ", or time.translation = \"stable\"" : "");
      o << buf;
    }
  }
  if (b.rolling_spring_limit > 0 && b.rotation_stable) {
    std::snprintf(buf, sizeof buf,
                  "  rolling spring: stable rotation, step limit: none (the explicit update's would be %.4g s, dt is "
                  "%.2f of it)\n",
                  b.rolling_spring_limit, scene.dt / b.rolling_spring_limit);
    o << buf;
  } else if (b.rolling_spring_limit > 0) {
    std::snprintf(buf, sizeof buf, "  rolling spring limit (checkerboard spin mode, Z = 5%s) %.4g s (dt is %.2f of it)\n",
                  b.rolling_dashpot_stable     ? ", with the strongest stable damping"
                  : b.rolling_dashpot_implicit ? ", with the implicit dashpot's damping"
                                               : "",
                  b.rolling_spring_limit,
                  scene.dt / b.rolling_spring_limit);
    o << buf;
    if (scene.dt > b.rolling_spring_limit) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: the time step exceeds the rolling-spring limit: expect the rolling springs to "
                    "oscillate unstably; use time.dt < %.3g s or a smaller material.rolling_friction\n",
                    b.rolling_spring_limit);
      o << buf;
    }
  }
  if (b.rolling_dashpot_limit > 0 && b.rolling_dashpot_implicit) {
    std::snprintf(buf, sizeof buf,
                  "  rolling dashpot: implicit scheme (time.rolling_dashpot = \"implicit\", solved over the contact "
                  "network each step), step limit: none (the explicit scheme's would be %.4g s, dt is %.2f of it)\n",
                  b.rolling_dashpot_limit, scene.dt / b.rolling_dashpot_limit);
    o << buf;
  } else if (b.rolling_dashpot_limit > 0 && b.rolling_dashpot_stable) {
    std::snprintf(buf, sizeof buf,
                  "  rolling dashpot: stable scheme (time.rolling_dashpot = \"stable\"), step limit: none "
                  "(the explicit scheme's would be %.4g s, dt is %.2f of it)\n",
                  b.rolling_dashpot_limit, scene.dt / b.rolling_dashpot_limit);
    o << buf;
  } else if (b.rolling_dashpot_limit > 0 && b.rotation_stable) {
    std::snprintf(buf, sizeof buf,
                  "  rolling dashpot: explicit update within the stable rotation (counted as 2 C_r / dt in the spin "
                  "inertia), step limit: none (with the explicit rotation %.4g s, dt is %.2f of it)\n",
                  b.rolling_dashpot_limit, scene.dt / b.rolling_dashpot_limit);
    o << buf;
  } else if (b.rolling_dashpot_limit > 0) {
    std::snprintf(buf, sizeof buf, "  rolling dashpot explicit-stability limit (checkerboard spin mode, Z = 5) %.4g s (dt is %.2f of it)\n",
                  b.rolling_dashpot_limit, scene.dt / b.rolling_dashpot_limit);
    o << buf;
    if (scene.dt > b.rolling_dashpot_limit) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: the time step exceeds the explicit rolling-dashpot limit: expect grains to "
                    "spin-jitter (rolling dashpot unstable); use time.dt < %.3g s or time.rolling_dashpot = \"implicit\" "
                    "to avoid it\n",
                    b.rolling_dashpot_limit);
      o << buf;
    }
  }
  if (b.rolling_dashpot_limit > 0) {
    // what the scheme applies of the damping the scene asks for (docs/theory/time-integration.md)
    std::snprintf(buf, sizeof buf,
                  "  rolling dashpot damping applied (%s scheme, checkerboard contact, Z = 5): C_eff / C_r = %.3f, "
                  "eta_eff = %.4g for eta_r = %.4g (C_r dt / I_s = %.3g, I_s = I / (2 Z))\n",
                  RollingDashpotSchemeName(scene.rolling_dashpot_scheme), b.rolling_dashpot_fraction,
                  b.rolling_dashpot_fraction * scene.material.rolling_damping, scene.material.rolling_damping,
                  b.rolling_dashpot_x);
    o << buf;
    if (b.rolling_dashpot_fraction < 0.9) {
      std::snprintf(buf, sizeof buf,
                    "  WARNING: the stable rolling dashpot applies %.0f %% of the rolling damping the scene asks "
                    "for at this step; time.rolling_dashpot = \"implicit\" applies all of it at any step\n",
                    100.0 * b.rolling_dashpot_fraction);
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
