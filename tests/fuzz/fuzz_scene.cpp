// libFuzzer target for the scene parser: any byte string given as a scene file must either
// parse into a scene or be refused with a InputError. Anything else (another exception escaping,
// a crash, an ASan/UBSan report, a hang) is a bug. Built with clang++ by tests/fuzz/CMakeLists.txt.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "dem/scene.h"
#include "common/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const gouge::dem::Scene scene = gouge::dem::ParseSceneText(text, "fuzz.toml");
    // a scene that parses must also resolve and parse again (the run folder's scene.toml)
    (void)gouge::dem::ParseSceneText(gouge::dem::ResolvedSceneToml(scene), "resolved.toml");
  } catch (const gouge::InputError&) {
    // refused with the one-line message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_scene: the parser let through a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
