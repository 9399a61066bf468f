// libFuzzer target for params.json as `gouge cosserat` reads it (cosserat/params.cpp over the JSON
// reader): any byte string given as params.json must either be refused with an InputError or give a
// parameter record from which, with the default solver settings, the layer is set up. Past the JSON
// reader (fuzz_json) this is the key schema: the entries' shape (value, stderr, unit), their units
// and ranges, and the combinations MakeSetup checks. Anything else (another exception escaping, a
// crash, an ASan/UBSan report, a hang) is a bug. Built with clang++ by tests/fuzz/CMakeLists.txt.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>
#include <vector>

#include "common/input_error.h"
#include "cosserat/params.h"

namespace {

std::string params_path;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "gouge-fuzz-params-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror("fuzz_params: mkdtemp");
    std::abort();
  }
  params_path = (fs::path(dir) / "params.json").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(params_path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    std::vector<std::string> warnings;
    const gouge::cosserat::ParamsFile params = gouge::cosserat::LoadParams(params_path, &warnings);
    for (const auto& [key, entry] : params.entries) {
      if (!std::isfinite(entry.value)) {
        std::fprintf(stderr, "fuzz_params: %s = %g passed the reader\n", key.c_str(), entry.value);
        std::abort();
      }
    }
    gouge::cosserat::SolverSettings settings;
    gouge::cosserat::ValidateSettings(settings);
    std::vector<gouge::cosserat::Stage> stages;
    (void)gouge::cosserat::MakeSetup(params, settings, &stages);
  } catch (const gouge::InputError&) {
    // refused with the one-line message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_params: the reader let through a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
