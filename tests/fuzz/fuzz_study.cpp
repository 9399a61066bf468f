// libFuzzer target for the study reader (study/study_file.cpp): any byte string given as a study file
// must either give a study whose every run's scene parses, or be refused with an InputError. Anything
// else (another exception escaping, a crash, an ASan/UBSan report, a hang) is a bug. The input is
// written as studies/fuzz.toml in a scratch folder that holds a copy of data/scenes, so that a study
// naming base = "../scenes/tiny.toml" finds its base scene as in the repository. Studies of more than
// kMaxFuzzRuns runs are skipped: each run's scene is parsed alike, and a study of the allowed 10,000
// runs takes minutes under the sanitizers (its time in the release build is bench/parse_time.sh's).
// Built with clang++ by tests/fuzz/CMakeLists.txt.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "common/input_error.h"
#include "common/toml_input.h"
#include "study/study_file.h"

namespace {

std::string study_path;
constexpr double kMaxFuzzRuns = 64;

// An upper bound of the runs of a study: the product of the lengths of every array in it (seeds, axis
// values and points, sets), each at least 1.
double RunBound(const toml::value& v) {
  double n = 1.0;
  if (v.is_array()) {
    n = std::max<double>(1.0, static_cast<double>(v.as_array().size()));
    for (const auto& e : v.as_array()) n *= RunBound(e);
  } else if (v.is_table()) {
    for (const auto& [k, e] : v.as_table()) n *= RunBound(e);
  }
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "gouge-fuzz-study-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror("fuzz_study: mkdtemp");
    std::abort();
  }
  fs::create_directories(fs::path(dir) / "studies");
  fs::copy(fs::path(GOUGE_SOURCE_DIR) / "data" / "scenes", fs::path(dir) / "scenes", fs::copy_options::recursive);
  study_path = (fs::path(dir) / "studies" / "fuzz.toml").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(study_path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    if (RunBound(gouge::ParseTomlText(std::string(reinterpret_cast<const char*>(data), size), "fuzz.toml")) >
        kMaxFuzzRuns) {
      return 0;
    }
  } catch (const gouge::InputError&) {
    // not TOML: the study reader must refuse it too, below
  }
  try {
    const gouge::study::Study study = gouge::study::ParseStudyFile(study_path);
    // a study that parses plans: every run names a job, and a job a run folder under the output
    const gouge::study::StudyPlan plan = gouge::study::MakePlan(study, "out");
    for (const auto& run : plan.runs) {
      if (run.job >= plan.jobs.size() || run.set >= study.sets.size() ||
          run.point.size() != study.sets[run.set].axes.size()) {
        std::fprintf(stderr, "fuzz_study: a run of the plan points outside it\n");
        std::abort();
      }
    }
  } catch (const gouge::InputError&) {
    // refused with the one-line message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_study: the reader let through a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
