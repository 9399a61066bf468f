// `gouge bench throughput SCENE`: packs and compacts the layer (not timed; or reuses a packing cached
// with --packed), then times N steps of the first shear stage and prints `particle-steps/s: VALUE`
// last (the figure bench/ compares with LIGGGHTS).
//
// Several variants of the same state can be timed side by side in one process, alternating windows
// of N steps round by round (--threads 1,2; --forced-rolling): each variant is its own engine started
// from the same packed state, so all run the same trajectory, and at the end their states are
// compared bit for bit. The timed loop is the shear stage's: the engine step with the bottom plate
// driven and the top-plate servo (dem/run.cpp RunStage), without the stage's output rows (one per
// output.timeseries_strain, i.e. tens of thousands of steps apart: their cost is timed separately).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

#include "apps/commands.h"
#include "dem/restart.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/servo.h"
#include "dem/threads.h"

namespace gouge::apps {

namespace {

/// VmHWM or VmRSS of this process from /proc/self/status, bytes (0 if unavailable).
double ProcStatus(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) == 0) return std::stod(line.substr(std::strlen(key) + 1)) * 1024.0;
  }
  return 0.0;
}

/// CPU time of this process (all threads), s.
double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Variant {
  std::string label;
  std::unique_ptr<dem::Engine> engine;
  std::vector<double> rates;  // particle-steps/s per round (wall clock)
  std::vector<double> cpu_rates;  // particle-steps/s per round, per second of this process's CPU time
  dem::StepProfile profile;   // over the timed windows
  double contacts = 0.0;      // contacts per grain (2 pairs + plates) / n at the end
  double pair_contacts = 0.0; // 2 pairs / n
  double sliding = 0.0;       // fraction of contacts at the Coulomb cap at the end
  double rolling_at_cap = 0.0;  // fraction of contacts with the rolling spring at its cap
  bool same_law = true;       // false for --law variants: another trajectory, no bit comparison
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

std::string Spread(const std::vector<double>& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "median %.4g (min %.4g, max %.4g, %zu rounds)", Median(v),
                *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()), v.size());
  return buf;
}

bool SameState(const dem::EngineState& a, const dem::EngineState& b) {
  const auto& p = a.particles;
  const auto& q = b.particles;
  return p.x == q.x && p.v == q.v && p.w == q.w && p.theta == q.theta && a.top.base_y == b.top.base_y &&
         a.top.force == b.top.force && a.bottom.force == b.bottom.force;
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "benchmarks");
  bench->require_subcommand(1);
  AddBenchAccuracyCommand(*bench);
  auto* cmd = bench->add_subcommand("throughput", "time N steps of the first shear stage after compaction");
  static std::string scene_path, out_dir, packed_dir, threads_text;
  static long long steps = 20000;
  static int repeat = 1;
  static bool forced_rolling = false;
  static std::vector<std::string> law_scenes;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("--steps", steps, "shear steps to time per window")->check(CLI::Range(1LL, 1000000000LL));
  // each count an integer 1-256 (a count of 0 or a typo ran one thread without a word before)
  const CLI::Validator thread_list(
      [](std::string& text) -> std::string {
        std::stringstream in(text);
        std::string item;
        int items = 0;
        while (std::getline(in, item, ',')) {
          std::size_t used = 0;
          int count = 0;
          try {
            count = std::stoi(item, &used);
          } catch (const std::exception&) {
            used = 0;
          }
          if (item.empty() || used != item.size() || count < 1 || count > 256) {
            return "each thread count must be an integer from 1 to 256, got '" + item + "'";
          }
          ++items;
        }
        return items > 0 ? "" : "needs at least one thread count";
      },
      "INT[,INT...]");
  cmd->add_option("--threads", threads_text,
                  "OpenMP threads, or a comma list of counts timed side by side (default: OMP_NUM_THREADS or 1)")
      ->check(thread_list);
  cmd->add_option("--repeat", repeat, "rounds of windows (variants alternate within a round)")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--forced-rolling", forced_rolling,
                "also time the rolling kernel forced on with the scene's mu_r (0 if the scene has no rolling "
                "resistance), side by side; its trajectory must equal the scene kernel's");
  cmd->add_option("--law", law_scenes,
                  "also time the contact law of this scene (same grains and dt) on the same packed state, side by "
                  "side (diagnosis: the cost of a law on a given packing); repeatable")
      ->check(CLI::ExistingFile);
  cmd->add_option("--packed", packed_dir,
                  "folder caching the compacted state (compacts into it once; reused while the scene is unchanged)");
  cmd->add_option("--out", out_dir, "run folder of the compaction (default: a temporary folder, removed afterwards)");
  cmd->callback([] {
    const dem::Scene scene = dem::ParseSceneFile(scene_path);
    int first_shear = -1;
    for (std::size_t k = 0; k < scene.stages.size() && first_shear < 0; ++k) {
      if (scene.stages[k].type == dem::StageSpec::Type::kShear) first_shear = static_cast<int>(k);
    }
    if (first_shear < 1) {
      throw gouge::InputError(scene_path, "stages", "", "needs a compress stage and then a shear stage to time");
    }
    std::vector<int> thread_counts;
    {
      std::stringstream in(threads_text);
      std::string item;
      while (std::getline(in, item, ',')) {
        thread_counts.push_back(std::stoi(item));  // checked by the option's validator
      }
      if (thread_counts.empty()) thread_counts.push_back(dem::DefaultThreads());
    }
    const double rss_start = ProcStatus("VmRSS:");

    // 1. the packed state: compaction stages of the scene (not timed), cached in --packed
    const std::uint64_t hash = dem::HashText(dem::ResolvedSceneToml(scene));
    const bool temporary = out_dir.empty() && packed_dir.empty();
    const std::string dir = !packed_dir.empty() ? packed_dir
                            : temporary ? (std::filesystem::temp_directory_path() /
                                           ("gouge-bench-" + std::to_string(::getpid()))).string()
                                        : out_dir;
    const std::string restart =
        (std::filesystem::path(dir) / "restart" / ("stage_" + std::to_string(first_shear - 1) + ".restart")).string();
    dem::EngineState packed;
    dem::RunProgress progress;
    bool cached = false;
    if (!packed_dir.empty() && std::filesystem::exists(restart)) {
      try {
        dem::ReadRestart(restart, hash, packed, progress);
        cached = true;
      } catch (const gouge::InputError& e) {
        std::printf("packed state not reused (%s): compacting again\n", e.what());
        cached = false;  // another scene: compact again
      }
    }
    double compaction_seconds = 0.0;
    if (!cached) {
      dem::SetThreads(*std::max_element(thread_counts.begin(), thread_counts.end()));  // same result, sooner
      dem::RunOptions options;
      options.out_dir = dir;
      options.force = true;
      options.progress = false;
      options.last_stage = first_shear - 1;
      const dem::RunSummary summary = dem::RunScene(scene, options);
      compaction_seconds = summary.wall_seconds;
      packed = dem::EngineState{};
      dem::ReadRestart(restart, hash, packed, progress);
    }
    std::printf("scene %s: %d grains; packed state %s (step %lld%s)\n", scene.name.c_str(), scene.count,
                cached ? "reused from" : "compacted into", static_cast<long long>(packed.step),
                cached ? "" : (", " + std::to_string(compaction_seconds) + " s, not timed").c_str());
    std::printf("  %s\n", restart.c_str());

    // 2. the variants, each an engine on a copy of the packed state
    std::vector<Variant> variants;
    const int scene_history = packed.list.history_size();
    for (int t : thread_counts) {
      Variant v;
      v.engine = std::make_unique<dem::Engine>(scene, packed);
      v.engine->set_threads(t);
      v.label = v.engine->kernel().Name() + ", " + std::to_string(t) + " thread" + (t > 1 ? "s" : "");
      variants.push_back(std::move(v));
      if (forced_rolling) {
        Variant f;
        dem::EngineState copy = packed;
        const int wide = dem::MakeForcedRollingKernel(scene, variants.back().engine->bottom_surface(),
                                                      variants.back().engine->top_surface())->HistorySize();
        dem::WidenHistory(copy, scene_history, wide);
        f.engine = std::make_unique<dem::Engine>(scene, std::move(copy), dem::MakeForcedRollingKernel);
        f.engine->set_threads(t);
        f.label = f.engine->kernel().Name() + " mu_r=" + std::to_string(scene.material.rolling_friction) + ", " +
                  std::to_string(t) + " thread" + (t > 1 ? "s" : "");
        variants.push_back(std::move(f));
      }
    }
    for (const std::string& law_path : law_scenes) {
      const dem::Scene other = dem::ParseSceneFile(law_path);
      if (other.count != scene.count || other.dt != scene.dt) {
        throw gouge::InputError(law_path, "particles.count", std::to_string(other.count),
                                "the same grain count and dt as the benchmarked scene");
      }
      Variant v;
      dem::EngineState copy = packed;
      const dem::PlateSurface probe_bottom(other.roughness, other.lx, other.tooth_width, other.tooth_height, true);
      const dem::PlateSurface probe_top(other.roughness, other.lx, other.tooth_width, other.tooth_height, false);
      dem::WidenHistory(copy, scene_history, dem::MakeForceKernel(other, probe_bottom, probe_top)->HistorySize());
      v.engine = std::make_unique<dem::Engine>(other, std::move(copy));
      v.engine->set_threads(thread_counts.front());
      v.label = v.engine->kernel().Name() + " (law of " + other.name + ") on this packing, " +
                std::to_string(thread_counts.front()) + " thread" + (thread_counts.front() > 1 ? "s" : "");
      v.same_law = false;
      variants.push_back(std::move(v));
    }
    const dem::StageSpec& st = scene.stages[first_shear];
    const double area = scene.lx * scene.lz;
    dem::Servo servo(scene.servo_gain, scene.servo_max_velocity, scene.servo_integral_time, scene.dt);
    servo.set_target(st.normal_stress * area);
    servo.set_approach(false);
    for (auto& v : variants) v.engine->state().bottom.velocity = Eigen::Vector3d(st.velocity, 0.0, 0.0);
    const double rss_engines = ProcStatus("VmRSS:");

    // 3. rounds of windows, the variants alternating
    std::vector<double> rss_rounds;
    for (int round = 0; round < repeat; ++round) {
      for (auto& v : variants) {
        dem::Engine& e = *v.engine;
        dem::EngineState& s = e.state();
        const dem::StepProfile before = e.profile();
        const double c0 = CpuSeconds();
        const auto t0 = std::chrono::steady_clock::now();
        long long done = 0;
        e.StepPlain([&] {
          s.top.velocity.y() = servo.Velocity(s.top.force.y(), s.servo_integral);
          return ++done < steps;
        });
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = CpuSeconds() - c0;
        v.rates.push_back(static_cast<double>(steps) * scene.count / wall);
        v.cpu_rates.push_back(static_cast<double>(steps) * scene.count / cpu);
        const dem::StepProfile d = e.profile() - before;
        v.profile.integrate += d.integrate;
        v.profile.neighbor += d.neighbor;
        v.profile.force += d.force;
        v.profile.steps += d.steps;
        v.profile.builds += d.builds;
        v.profile.cell_test += d.cell_test;
        v.profile.cell_tests += d.cell_tests;
      }
      rss_rounds.push_back(ProcStatus("VmRSS:"));
    }

    // 4. contacts per grain and the cost of an output (recording) step, on the first variant's state
    for (auto& v : variants) {
      dem::StepRecord rec;
      dem::Engine& e = *v.engine;
      // a recording evaluation on a copy, so that the compared trajectories stay untouched
      dem::EngineState copy = e.state();
      e.kernel().Compute(copy, &rec);
      v.contacts = (2.0 * rec.particle_contacts + rec.plate_contacts) / scene.count;
      v.pair_contacts = 2.0 * rec.particle_contacts / scene.count;
      const double all = std::max(1, rec.particle_contacts + rec.plate_contacts);
      v.sliding = rec.sliding / all;
      v.rolling_at_cap = rec.rolling_at_cap / all;
    }
    double record_ratio = 0.0;
    {
      dem::Engine probe(scene, variants.front().engine->state());
      probe.set_threads(variants.front().engine->threads());
      const int k = 50;
      dem::StepRecord rec;
      const auto a = std::chrono::steady_clock::now();
      for (int i = 0; i < k; ++i) probe.Step();
      const auto b = std::chrono::steady_clock::now();
      for (int i = 0; i < k; ++i) {
        rec = dem::StepRecord{};
        probe.Step(&rec);
      }
      const auto c = std::chrono::steady_clock::now();
      record_ratio = std::chrono::duration<double>(c - b).count() / std::chrono::duration<double>(b - a).count();
    }

    // 5. report
    const Variant& ref = variants.front();
    for (const auto& v : variants) {
      const auto& pr = v.profile;
      const double total = pr.integrate + pr.neighbor + pr.force;
      std::printf("variant %s\n", v.label.c_str());
      std::printf("  pair loop: %s\n", v.engine->kernel().LoopDescription().c_str());
      std::printf("  particle-steps/s %s\n", Spread(v.rates).c_str());
      std::printf("  particle-steps per CPU-second %s (all threads' CPU time; robust to a loaded machine for 1 thread)\n",
                  Spread(v.cpu_rates).c_str());
      std::printf("  contacts per grain %.3f at the end (pairs counted at both grains, plate contacts once)\n",
                  v.contacts);
      std::printf("  pair contacts per grain %.3f (as LIGGGHTS' compute contact/atom)\n", v.pair_contacts);
      std::printf("  contacts sliding (Coulomb cap) %.1f %%, rolling spring at its cap %.1f %%; neighbour-list "
                  "pairs per grain %.2f\n",
                  100 * v.sliding, 100 * v.rolling_at_cap,
                  static_cast<double>(v.engine->state().list.partners().size()) / scene.count);
      std::printf("  step profile: force %.1f %%, neighbour builds %.1f %% (%lld builds, one per %.0f steps), "
                  "integration %.1f %%; %.0f ns per particle-step inside Engine::Step\n",
                  100 * pr.force / total, 100 * pr.neighbor / total, static_cast<long long>(pr.builds),
                  pr.builds > 0 ? static_cast<double>(pr.steps) / pr.builds : 0.0, 100 * pr.integrate / total,
                  1e9 * total / (static_cast<double>(pr.steps) * scene.count));
      if (const std::string team = v.engine->kernel().TeamProfile(); !team.empty()) {
        std::printf("  threaded force passes, us per step: %s\n", team.c_str());
      }
      if (pr.cell_tests > 0) {
        std::printf("  cell-local rebuild test ran in %lld steps (%.0f %% of them), %.1f us each = %.2f %% of the "
                    "mean step\n",
                    static_cast<long long>(pr.cell_tests), 100.0 * static_cast<double>(pr.cell_tests) / pr.steps,
                    1e6 * pr.cell_test / pr.cell_tests, 100.0 * (pr.cell_test / pr.cell_tests) / (total / pr.steps));
      }
      if (&v != &ref) {
        std::vector<double> ratio;
        for (std::size_t r = 0; r < v.rates.size(); ++r) ratio.push_back(v.rates[r] / ref.rates[r]);
        std::printf("  ratio to the first variant, round by round: %s\n", Spread(ratio).c_str());
        if (v.same_law) std::printf("  state after %lld steps bit-identical to the first variant's: %s\n",
                    static_cast<long long>(v.profile.steps),
                    SameState(v.engine->state(), ref.engine->state()) ? "yes" : "NO");
      }
    }
    std::printf("output step (recording kernel) costs %.2fx a plain step\n", record_ratio);
    std::printf("memory: peak RSS %.1f MB; RSS %.1f MB before the engines, %.1f MB after building %zu of them "
                "(%.0f bytes per grain per engine incl. the packed copy); RSS after round 1 %.1f MB, after round %d "
                "%.1f MB\n",
                ProcStatus("VmHWM:") / 1e6, rss_start / 1e6, rss_engines / 1e6, variants.size(),
                (rss_engines - rss_start) / (static_cast<double>(variants.size() + 1) * scene.count),
                rss_rounds.front() / 1e6, repeat, rss_rounds.back() / 1e6);
    if (temporary) std::filesystem::remove_all(dir);
    std::printf("particle-steps/s: %.4g\n", Median(ref.rates));
  });
}

}  // namespace gouge::apps
