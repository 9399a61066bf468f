// Reading a JSON document for every JSON file gouge reads (params.json, a run's homogenization
// results, a study's records), so that each refuses a damaged file the same way: one InputError naming
// the file and what is wrong. The size and nesting limits of common/input_limits.h are checked before
// nlohmann::json sees the text, and an object that names a key twice is refused (nlohmann::json keeps
// the last silently, which would hide a hand edit that did not take).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace gouge {

/// Parses `text` (read from `source`) as JSON. Throws InputError with key "(syntax)" for text past the
/// limits, invalid JSON, a duplicate key or a number outside the range of a double; never anything else.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

/// Reads the file at `path` (at most kMaxJsonBytes) and parses it as ParseJsonText does; `what` says
/// what the file should be, for the message when it cannot be read.
nlohmann::json ParseJsonFile(const std::string& path, const std::string& what = "a readable JSON file");

}  // namespace gouge
