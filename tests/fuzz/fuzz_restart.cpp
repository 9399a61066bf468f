// libFuzzer target for the restart reader (dem/restart.cpp, what `gouge run --resume` reads): any byte
// string given as a restart file must either be refused with an InputError or give an engine state
// whose every index and size the engine follows fits (the neighbour list is tested for a rebuild and
// rebuilt from it, as a resumed run does at its first steps). Anything else (another exception
// escaping, a crash, an ASan/UBSan report, a hang) is a bug.
// Each section of the file carries a checksum, so that a mutated file would almost always stop at the
// first checksum: the harness recomputes the checksum of every section it can delimit before reading,
// which makes the fuzzer a writer of damaged files that still pass their checksums (a file written by
// a faulty program, or made by hand). The scene hash expected is the file's own, for the same reason.
// Built with clang++ by tests/fuzz/CMakeLists.txt.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "common/input_error.h"
#include "dem/restart.h"

namespace {

std::string restart_path;

// magic (8 bytes), version (4), then sections: tag (4), length (8), hash (8), payload
void FixChecksums(std::string& bytes) {
  std::size_t at = 12;
  while (at + 20 <= bytes.size()) {
    std::uint64_t length = 0;
    std::memcpy(&length, bytes.data() + at + 4, sizeof length);
    if (length > bytes.size() - at - 20) return;
    const std::uint64_t hash = gouge::dem::HashText(bytes.substr(at + 20, length));
    std::memcpy(bytes.data() + at + 12, &hash, sizeof hash);
    at += 20 + length;
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  namespace fs = std::filesystem;
  std::string dir = (fs::temp_directory_path() / "gouge-fuzz-restart-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) {
    std::perror("fuzz_restart: mkdtemp");
    std::abort();
  }
  restart_path = (fs::path(dir) / "latest.restart").string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  FixChecksums(bytes);
  {
    std::ofstream out(restart_path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  try {
    std::int64_t step = 0;
    gouge::dem::RunProgress header;
    gouge::dem::ReadRestartHeader(restart_path, step, header);
    gouge::dem::EngineState state;
    gouge::dem::RunProgress progress;
    gouge::dem::ReadRestart(restart_path, header.scene_hash, state, progress);
    // what a resumed run does with the list before its first force pass
    auto& list = state.list;
    (void)list.NeedsRebuild(state.particles, state.box);
    double first = 0.0, second = 0.0;
    list.TwoLargestDisplacements(state.particles, state.box, 1, first, second);
    (void)list.CloseGrainsMayHaveMet(state.particles, state.box, list.skin(), first, second);
    list.Build(state.particles, state.box, list.skin(), list.history_size());
    for (std::size_t k = 0; k < list.partners().size(); ++k) {
      if (list.partners()[k] < 0 || list.partners()[k] >= state.particles.size()) {
        std::fprintf(stderr, "fuzz_restart: a rebuilt list names a grain outside the state\n");
        std::abort();
      }
    }
  } catch (const gouge::InputError&) {
    // refused with the one-line message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_restart: the reader let through a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
