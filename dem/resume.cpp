#include "dem/resume.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/input_error.h"

namespace gouge::dem {

namespace {
namespace fs = std::filesystem;
}  // namespace

Scene ReadResumeScene(const std::string& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) {
    throw InputError("command line", "--resume", run_dir, "no such folder: give a run folder written by gouge run");
  }
  const fs::path scene = fs::path(run_dir) / "scene.toml";
  if (!fs::exists(scene, ec)) {
    throw InputError(scene.string(), "--resume", run_dir,
                     "missing: --resume needs a run folder written by gouge run (scene.toml, restart/)");
  }
  return ParseSceneFile(scene.string());
}

std::string ChooseRestart(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "restart";
  std::string best;
  std::int64_t best_step = -1;
  int best_stage = -1;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const bool candidate = name == "latest.restart" || (name.rfind("stage_", 0) == 0 && e.path().extension() == ".restart");
    if (!candidate) continue;  // failed.restart (a state that blew up) and *.tmp are never resumed
    std::int64_t step = 0;
    RunProgress progress;
    ReadRestartHeader(e.path().string(), step, progress);
    // a stage-end file points at the next stage, so at equal steps it is the later of the two
    if (step > best_step || (step == best_step && progress.stage > best_stage)) {
      best = e.path().string();
      best_step = step;
      best_stage = progress.stage;
    }
  }
  if (best.empty()) {
    throw InputError(dir.string(), "--resume", run_dir,
                     "no restart file (stage_K.restart or latest.restart) to continue from");
  }
  return best;
}

std::vector<std::array<double, kTimeseriesColumnCount>> TruncateTimeseriesCsv(const std::string& path,
                                                                             std::int64_t last_step) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "--resume", "", "missing or unreadable: cannot continue the time series");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  std::string header;
  for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) header += std::string(k ? "," : "") + kTimeseriesColumns[k];
  if (text.compare(0, header.size() + 1, header + "\n") != 0) {
    const std::string first = text.substr(0, text.find('\n'));
    if (first.rfind("step,time,", 0) == 0) {  // a gouge time series, of another version's columns
      const auto columns = std::count(first.begin(), first.end(), ',') + 1;
      throw InputError(path, "--resume", std::to_string(columns) + " columns",
                       "the " + std::to_string(kTimeseriesColumnCount) +
                           " columns of this gouge's time series: the run was written by another version; "
                           "run it anew");
    }
    throw InputError(path, "--resume", "", "not a gouge time series (header differs)");
  }
  std::vector<std::array<double, kTimeseriesColumnCount>> rows;
  std::string kept = header + "\n";
  std::size_t pos = header.size() + 1;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // a row cut by a kill: not complete, dropped
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    std::array<double, kTimeseriesColumnCount> values{};
    std::size_t count = 0;
    const char* c = line.c_str();
    while (count < values.size()) {
      char* next = nullptr;
      values[count++] = std::strtod(c, &next);
      if (next == c) { count = 0; break; }
      c = next;
      if (*c != ',') break;
      ++c;
    }
    if (count != values.size() || *c != '\0') break;  // a malformed row ends what can be trusted
    if (values[0] > static_cast<double>(last_step)) break;  // rows are in step order: the rest is later
    rows.push_back(values);
    kept += line + "\n";
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << kept;
    if (!out) throw InputError(tmp, "--resume", "", "cannot be written");
  }
  fs::rename(tmp, path);
  return rows;
}

}  // namespace gouge::dem
