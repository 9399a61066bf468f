#include "common/json_input.h"

#include <cmath>
#include <set>
#include <vector>

#include "common/input_error.h"
#include "common/input_limits.h"

namespace gouge {

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  CheckTextShape(text, source, TextSyntax::kJson);
  // the keys seen so far in each object that is open
  std::vector<std::set<std::string>> open;
  const nlohmann::json::parser_callback_t refuse_duplicates = [&](int, nlohmann::json::parse_event_t event,
                                                                 nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) {
      open.emplace_back();
    } else if (event == Event::object_end) {
      if (!open.empty()) open.pop_back();
    } else if (event == Event::value && parsed.is_number_float() && !std::isfinite(parsed.get<double>())) {
      // 1e400 reads as inf: a number no double holds is refused, not carried on as inf (or as null)
      throw InputError(source, "(syntax)", "a number past 1.8e308", "numbers within the range of a double");
    } else if (event == Event::key && !open.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!open.back().insert(key).second) {
        throw InputError(source, "(syntax)", "\"" + key + "\"",
                         "a key named once in its object (this one is given twice; JSON readers differ in "
                         "which they keep)");
      }
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, refuse_duplicates);
  } catch (const nlohmann::json::exception& e) {
    std::string msg = e.what();
    for (char& c : msg) c = c == '\n' ? ' ' : c;
    throw InputError(source, "(syntax)", "", "valid JSON: " + msg);
  }
}

nlohmann::json ParseJsonFile(const std::string& path, const std::string& what) {
  return ParseJsonText(ReadBoundedFile(path, kMaxJsonBytes, what), path);
}

}  // namespace gouge
