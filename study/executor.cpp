#include "study/executor.h"

#include <mpi.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/input_error.h"
#include "common/json_input.h"
#include "common/mpi_leak_pause.h"
#include "dem/resume.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "dem/stop_signal.h"
#include "dem/threads.h"

extern char** environ;

namespace gouge::study {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kDoneMarker = "study_done.json";
constexpr const char* kRunCompleteMarker = "run_complete.json";
constexpr const char* kRunningMarker = "study_running.json";

// What a folder holds when the executor starts.
enum Initial : int { kFresh = 0, kPartial = 1, kRunComplete = 2, kFinished = 3 };

void EnsureMpi() {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) return;
  int provided = 0;
  {
    const LeakCheckPause pause;  // OpenMPI's own allocations (common/mpi_leak_pause.h)
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  }
  std::atexit([] {
    int finalized = 0;
    MPI_Finalized(&finalized);
    const LeakCheckPause pause;
    if (!finalized) MPI_Finalize();
  });
}

// FNV-1a, 64 bit: a stable hash of the job's scene text for the markers.
std::string HashText(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void WriteJson(const fs::path& path, const nlohmann::json& j) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

void WriteText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

bool ReadJson(const fs::path& path, nlohmann::json* j) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return false;
  try {
    *j = ParseJsonFile(path.string());
    return true;
  } catch (const InputError&) {
    return false;
  }
}

// The job's scene and the run folder's scene.toml resolve to the same scene (the job text may be
// formatted differently by another build, e.g. in the order of its keys).
bool SameResolvedScene(const RunJob& job, const fs::path& dir) {
  try {
    dem::Scene a = dem::ParseSceneText(job.scene_text, job.source);
    dem::Scene b = dem::ParseSceneFile((dir / "scene.toml").string());
    a.source.clear();
    b.source.clear();
    return dem::ResolvedSceneToml(a) == dem::ResolvedSceneToml(b);
  } catch (const std::exception&) {
    return false;
  }
}

// The state of a job's folder; throws InputError if a marker names another scene.
int Inspect(const RunJob& job) {
  const fs::path dir(job.dir);
  std::error_code ec;
  if (!fs::exists(dir, ec) || fs::is_empty(dir, ec)) return kFresh;
  const std::string hash = HashText(job.scene_text);
  for (const char* marker : {kDoneMarker, kRunCompleteMarker}) {
    nlohmann::json j;
    if (!ReadJson(dir / marker, &j)) continue;
    if (j.value("scene_hash", std::string()) != hash && !SameResolvedScene(job, dir)) {
      throw InputError((dir / marker).string(), "scene_hash", j.value("scene_hash", std::string("?")),
                       "the run folder of " + job.id + " holds another scene than the study now asks for (" + hash +
                           "): remove the folder to recompute it, or write the study to another --out");
    }
    return marker == std::string(kDoneMarker) ? kFinished : kRunComplete;
  }
  return kPartial;
}

std::string SelfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

// Homogenize()'s exit code when a stop signal ended the child before it finished.
constexpr int kHomogenizeInterrupted = -2;

// `gouge homogenize DIR --quiet`, output in DIR/homogenize.log. Spawned rather than called: homogenize's
// driver lives in apps/ (it reads run folders through dem/'s readers and must not become engine code),
// a child process frees its snapshot memory when it ends, and OpenMPI 4.1 with the shared-memory
// transport tolerates posix_spawn from a rank (checked with mpirun -np 2 in tests/study). Returns the
// exit code (0 checks passed, 1 a consistency check failed: outputs written), -1 if it could not run,
// or kHomogenizeInterrupted. A SIGINT/SIGTERM to the rank is passed on to the child, which is waited
// for: a child left running would still be writing into the folder when the study is resumed, and the
// resumed study's own homogenization of that folder would race it.
int Homogenize(const std::string& exe, const std::string& dir, std::string* error) {
  if (dem::StopSignal() != 0) return kHomogenizeInterrupted;
  const std::string log = (fs::path(dir) / "homogenize.log").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> args = {exe, "homogenize", dir, "--quiet"};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    *error = "cannot start " + exe + ": " + std::strerror(rc);
    return -1;
  }
  // Polled rather than a blocking waitpid: the signal may be delivered to any of the rank's threads,
  // so this one's waitpid would not see EINTR.
  int status = 0;
  bool passed_on = false;
  while (true) {
    const pid_t r = waitpid(pid, &status, passed_on ? 0 : WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) {
      *error = std::string("waitpid: ") + std::strerror(errno);
      return -1;
    }
    if (r == 0 && dem::StopSignal() != 0) {
      kill(pid, dem::StopSignal());
      passed_on = true;
      continue;
    }
    if (r == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (passed_on) return kHomogenizeInterrupted;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  *error = "gouge homogenize ended by signal " + std::to_string(WTERMSIG(status));
  return -1;
}

// The fraction of a run done, from the last row of its timeseries.csv (shear steps over the total).
double RunFraction(const RunJob& job, const dem::Scene& scene) {
  std::ifstream in(fs::path(job.dir) / "timeseries.csv", std::ios::binary);
  if (!in) return 0.0;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - 4096);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  std::vector<std::string> lines;
  std::stringstream ss(tail);
  for (std::string l; std::getline(ss, l);) lines.push_back(l);
  if (lines.size() < 2) return 0.0;
  const std::string& last = lines[lines.size() - 2];  // the last line may be incomplete
  std::vector<double> cols;
  std::stringstream ls(last);
  for (std::string c; std::getline(ls, c, ',');) cols.push_back(std::atof(c.c_str()));
  if (cols.size() < 5) return 0.0;
  const int stage = static_cast<int>(cols[2]);
  // a shear stage takes steps in proportion to strain / velocity (at about the same layer height)
  double total = 0.0, done = 0.0;
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    const dem::StageSpec& sp = scene.stages[k];
    if (sp.type != dem::StageSpec::Type::kShear || sp.velocity <= 0.0) continue;
    total += sp.strain / sp.velocity;
    if (static_cast<int>(k) < stage) done += sp.strain / sp.velocity;
    if (static_cast<int>(k) == stage) done += std::min(cols[4], sp.strain) / sp.velocity;
  }
  return total > 0.0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
}

std::string Clock2(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e8) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

// Rank 0's progress lines: reads the markers of every job (the ranks share the study folder).
class Monitor {
 public:
  Monitor(const std::vector<RunJob>& jobs, const std::vector<dem::Scene>& scenes, const std::vector<int>& initial,
          const ExecuteOptions& o, int ranks)
      : jobs_(jobs), scenes_(scenes), initial_(initial), o_(o), ranks_(ranks), start_(Clock::now()) {
    thread_ = std::thread([this] { Loop(); });
  }
  ~Monitor() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

  /// One line now.
  std::string Line() const {
    int done = 0, skipped = 0, running = 0;
    double fraction_left_running = 0.0;
    std::vector<double> per_run;  // wall seconds of runs done in this invocation, or estimates
    const auto now = std::chrono::system_clock::now();
    for (std::size_t i = 0; i < jobs_.size(); ++i) {
      const fs::path dir(jobs_[i].dir);
      if (initial_[i] == kFinished) {
        ++done;
        ++skipped;
        continue;
      }
      nlohmann::json j;
      if (ReadJson(dir / kDoneMarker, &j)) {
        ++done;
        per_run.push_back(j.value("wall_seconds", 0.0));
        continue;
      }
      if (ReadJson(dir / kRunningMarker, &j)) {
        ++running;
        const double f = RunFraction(jobs_[i], scenes_[i]);
        fraction_left_running += 1.0 - f;
        const double started = j.value("started_unix", 0.0);
        const double elapsed =
            std::chrono::duration<double>(now.time_since_epoch()).count() - started;
        if (f > 0.1 && elapsed > 0.0) per_run.push_back(elapsed / f);
      }
    }
    const int total = static_cast<int>(jobs_.size());
    const int left = total - done - running;
    double eta = -1.0;
    if (!per_run.empty()) {
      double mean = 0.0;
      for (double x : per_run) mean += x / static_cast<double>(per_run.size());
      eta = mean * (left + fraction_left_running) / std::max(1, std::min(ranks_, left + running));
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    char buf[512];
    std::snprintf(buf, sizeof buf, "study%s%s: %d/%d runs done (%d skipped), %d running, %d left; elapsed %s, ETA %s",
                  o_.title.empty() ? "" : " ", o_.title.c_str(), done, total, skipped, running, left,
                  Clock2(elapsed).c_str(), Clock2(eta).c_str());
    return buf;
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    std::string last;
    auto last_print = Clock::now() - std::chrono::hours(1);
    while (!stop_) {
      cv_.wait_for(lock, std::chrono::seconds(2));
      if (stop_) break;
      const std::string line = Line();
      const double since = std::chrono::duration<double>(Clock::now() - last_print).count();
      // a line when a count changes, and at least every progress_seconds
      const std::string counts = line.substr(0, line.find("; elapsed"));
      if (counts != last || since >= o_.progress_seconds) {
        std::fprintf(stderr, "%s\n", line.c_str());
        std::fflush(stderr);
        last = counts;
        last_print = Clock::now();
      }
    }
  }

  const std::vector<RunJob>& jobs_;
  const std::vector<dem::Scene>& scenes_;
  const std::vector<int>& initial_;
  const ExecuteOptions& o_;
  int ranks_;
  Clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

JobOutcome RunOne(const RunJob& job, const dem::Scene& parsed, int initial, const ExecuteOptions& o, int rank,
                  bool* interrupted) {
  const auto t0 = Clock::now();
  const fs::path dir(job.dir);
  JobOutcome out;
  out.id = job.id;
  out.dir = job.dir;
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const std::string hash = HashText(job.scene_text);
  std::error_code ec;
  fs::create_directories(dir, ec);
  WriteJson(dir / kRunningMarker,
            {{"id", job.id},
             {"rank", rank},
             {"started_unix", std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count()}});
  bool resumed = initial == kRunComplete;
  try {
    if (initial < kRunComplete) {
      std::string restart;
      if (initial == kPartial) {
        try {
          restart = dem::ChooseRestart(job.dir);
        } catch (const InputError&) {
          restart.clear();  // killed before its first restart file: start afresh
        }
      }
      const std::string final_restart = "stage_" + std::to_string(parsed.stages.size() - 1) + ".restart";
      if (!restart.empty() && fs::path(restart).filename() == final_restart) {
        resumed = true;  // the DEM part ended before the process was stopped
        out.message = "DEM part had finished; ";
      } else {
        dem::RunOptions ro;
        ro.out_dir = job.dir;
        ro.progress = false;
        ro.handle_signals = true;
        ro.command_line = "gouge study" + (o.title.empty() ? std::string() : " " + o.title) + ": run " + job.id;
        dem::Scene scene = parsed;
        if (!restart.empty()) {
          ro.resume = true;
          scene = dem::ReadResumeScene(job.dir);
          resumed = true;
        } else {
          ro.force = true;
          fs::remove(dir / kRunCompleteMarker, ec);
          fs::remove(dir / kDoneMarker, ec);
        }
        const dem::RunSummary summary = dem::RunScene(scene, ro);
        if (summary.stopped) {
          *interrupted = true;
          out.state = JobOutcome::State::kFailed;
          out.wall_seconds = seconds();
          out.message = "interrupted at step " + std::to_string(summary.steps) + " (state in " +
                        summary.stop_restart + "); run the study again to resume";
          fs::remove(dir / kRunningMarker, ec);
          return out;
        }
        if (summary.resumed_from_step >= 0) {
          out.message = "resumed from step " + std::to_string(summary.resumed_from_step) + "; ";
        }
        WriteText(dir / "run_summary.txt", dem::FormatSummary(scene, summary));
      }
      WriteJson(dir / kRunCompleteMarker, {{"id", job.id}, {"scene_hash", hash}});
    } else {
      out.message = "DEM part had finished; ";
    }
    if (job.homogenize) {
      const std::string exe = o.gouge_binary.empty() ? SelfExe() : o.gouge_binary;
      std::string error;
      out.homogenize_exit = Homogenize(exe, job.dir, &error);
      if (out.homogenize_exit == kHomogenizeInterrupted) {
        *interrupted = true;
        out.state = JobOutcome::State::kFailed;
        out.homogenize_exit = -1;
        out.wall_seconds = seconds();
        out.message += "interrupted during its homogenization (the DEM part is kept); run the study again to finish it";
        fs::remove(dir / kRunningMarker, ec);
        return out;
      }
      if (out.homogenize_exit != 0 && out.homogenize_exit != 1) {
        out.state = JobOutcome::State::kFailed;
        out.wall_seconds = seconds();
        out.message += (error.empty() ? "gouge homogenize exited with " + std::to_string(out.homogenize_exit) : error) +
                       "; see " + (dir / "homogenize.log").string();
        fs::remove(dir / kRunningMarker, ec);
        return out;
      }
      if (out.homogenize_exit == 1) out.message += "homogenize: a consistency check failed (homogenize_summary.txt); ";
    }
    out.state = resumed ? JobOutcome::State::kResumed : JobOutcome::State::kDone;
    out.wall_seconds = seconds();
    if (!out.message.empty()) out.message.resize(out.message.size() - 2);  // the trailing "; "
    WriteJson(dir / kDoneMarker, {{"id", job.id},
                                  {"scene_hash", hash},
                                  {"state", StateName(out.state)},
                                  {"wall_seconds", out.wall_seconds},
                                  {"homogenize_exit", out.homogenize_exit},
                                  {"message", out.message},
                                  {"rank", rank}});
  } catch (const std::exception& e) {
    out.state = JobOutcome::State::kFailed;
    out.wall_seconds = seconds();
    out.message = e.what();
  }
  fs::remove(dir / kRunningMarker, ec);
  return out;
}

nlohmann::json ToJson(const JobOutcome& o, std::size_t index) {
  return {{"index", index},          {"state", static_cast<int>(o.state)}, {"wall_seconds", o.wall_seconds},
          {"message", o.message},    {"homogenize_exit", o.homogenize_exit}};
}

}  // namespace

const char* StateName(JobOutcome::State s) {
  switch (s) {
    case JobOutcome::State::kDone: return "done";
    case JobOutcome::State::kSkipped: return "skipped";
    case JobOutcome::State::kResumed: return "resumed";
    case JobOutcome::State::kFailed: return "failed";
  }
  return "?";
}

int MpiRank() {
  EnsureMpi();
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int MpiSize() {
  EnsureMpi();
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

std::vector<JobOutcome> ExecuteJobs(const std::vector<RunJob>& jobs, const ExecuteOptions& options) {
  const int rank = MpiRank();
  const int size = MpiSize();

  // Checks before anything is written (every rank does them on the same inputs and throws alike).
  std::set<std::string> ids, dirs;
  std::vector<dem::Scene> scenes;
  for (const RunJob& job : jobs) {
    if (job.id.empty() || job.id.find('/') != std::string::npos) {
      throw InputError(job.source, "id", job.id, "a non-empty run id without '/'");
    }
    if (!ids.insert(job.id).second) throw InputError(job.source, "id", job.id, "a run id used by one job only");
    const std::string d = fs::weakly_canonical(fs::path(job.dir)).string();
    if (!dirs.insert(d).second) throw InputError(job.source, "dir", job.dir, "a run folder used by one job only");
    scenes.push_back(dem::ParseSceneText(job.scene_text, job.source));
  }
  std::vector<int> initial;
  for (const RunJob& job : jobs) initial.push_back(Inspect(job));
  MPI_Barrier(MPI_COMM_WORLD);  // every rank has looked before any rank writes
  if (rank == 0) {
    std::error_code ec;
    for (const RunJob& job : jobs) fs::remove(fs::path(job.dir) / kRunningMarker, ec);  // stale from a kill
  }
  MPI_Barrier(MPI_COMM_WORLD);

  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (initial[i] != kFinished) pending.push_back(i);
  }
  if (options.threads_per_run > 0) dem::SetThreads(options.threads_per_run);

  std::vector<std::pair<std::size_t, JobOutcome>> mine;
  {
    std::unique_ptr<Monitor> monitor;
    if (rank == 0 && options.progress) monitor = std::make_unique<Monitor>(jobs, scenes, initial, options, size);
    // A SIGINT/SIGTERM from here on (mpirun passes them to the ranks; so do batch systems at a time
    // limit) stops the run going at its next step with a restart file, or its homogenization child,
    // and no rank starts another run; the study then reports what is finished and how to resume.
    // Outside RunScene's own scope the signal would otherwise end the rank by default, between runs
    // or in a rank waiting below for the others, before the outcomes are gathered and printed.
    dem::StopSignalScope signals(true);
    bool interrupted = false;
    for (std::size_t p = static_cast<std::size_t>(rank); p < pending.size(); p += static_cast<std::size_t>(size)) {
      const std::size_t i = pending[p];
      if (interrupted || dem::StopSignal() != 0) {
        JobOutcome o;
        o.id = jobs[i].id;
        o.dir = jobs[i].dir;
        o.state = JobOutcome::State::kFailed;
        o.message = "not started: the study was interrupted; run it again to continue";
        mine.push_back({i, o});
        continue;
      }
      mine.push_back({i, RunOne(jobs[i], scenes[i], initial[i], options, rank, &interrupted)});
    }
    // Wait for the other ranks without spinning (OpenMPI's blocking collectives busy-poll, which would
    // take a core from the ranks still running), with rank 0's progress lines going on meanwhile.
    MPI_Request request;
    MPI_Ibarrier(MPI_COMM_WORLD, &request);
    for (int finished = 0; !finished;) {
      MPI_Test(&request, &finished, MPI_STATUS_IGNORE);
      if (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  // Every rank learns every outcome.
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [i, o] : mine) list.push_back(ToJson(o, i));
  const std::string text = list.dump();
  int length = static_cast<int>(text.size());
  std::vector<int> lengths(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size), 0);
  MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (int r = 1; r < size; ++r) offsets[static_cast<std::size_t>(r)] = offsets[static_cast<std::size_t>(r - 1)] + lengths[static_cast<std::size_t>(r - 1)];
  std::string all(static_cast<std::size_t>(offsets.back() + lengths.back()), '\0');
  MPI_Allgatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR, MPI_COMM_WORLD);

  std::vector<JobOutcome> outcomes(jobs.size());
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    outcomes[i].id = jobs[i].id;
    outcomes[i].dir = jobs[i].dir;
    if (initial[i] == kFinished) {
      outcomes[i].state = JobOutcome::State::kSkipped;
      nlohmann::json j;
      if (ReadJson(fs::path(jobs[i].dir) / kDoneMarker, &j)) outcomes[i].homogenize_exit = j.value("homogenize_exit", -1);
      outcomes[i].message = "finished before";
    }
  }
  for (int r = 0; r < size; ++r) {
    const auto part = nlohmann::json::parse(all.substr(static_cast<std::size_t>(offsets[static_cast<std::size_t>(r)]),
                                                       static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)])));
    for (const auto& e : part) {
      JobOutcome& o = outcomes[e.at("index").get<std::size_t>()];
      o.state = static_cast<JobOutcome::State>(e.at("state").get<int>());
      o.wall_seconds = e.at("wall_seconds").get<double>();
      o.message = e.at("message").get<std::string>();
      o.homogenize_exit = e.at("homogenize_exit").get<int>();
    }
  }
  return outcomes;
}

}  // namespace gouge::study
