// libFuzzer target for the JSON reader every params.json and result file goes through
// (common/json_input): any byte string must either parse or be refused with an InputError (past the
// limits, not JSON, a key twice). Anything else (another exception, a crash, an ASan/UBSan report, a
// hang) is a bug. Built with clang++ by tests/fuzz/CMakeLists.txt.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "common/input_error.h"
#include "common/json_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = gouge::ParseJsonText(text, "fuzz.json");
    // what parses must print and parse again to the same value (params.json is rewritten so)
    if (gouge::ParseJsonText(j.dump(), "dumped.json") != j) {
      std::fprintf(stderr, "fuzz_json: the value changed on a round trip\n");
      std::abort();
    }
  } catch (const gouge::InputError&) {
    // refused with the one-line message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_json: the reader let through a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
