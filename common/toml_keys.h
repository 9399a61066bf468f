// Reading a TOML table against declared keys (common/key_schema.h): nested tables give dotted paths,
// every key must be declared (or a unit alias of one), every value passes CheckValue.
#pragma once

#include <string>
#include <vector>

#include <toml.hpp>

#include "common/key_schema.h"

namespace gouge {

/// "file:line" of a value, or the file when toml11 knows no line.
std::string WhereInToml(const std::string& source, const toml::value& v);
/// The value as the user wrote it, on one line (toml11 prints arrays over several lines).
std::string WrittenToml(const toml::value& v);
/// The value in the format-neutral form CheckValue takes.
RawValue RawFromToml(const toml::value& v);

/// Reads every key of `table` (under `prefix`, "" at the top level) into `out`, checking each against
/// out.keys(). Throws InputError for an unknown key, a key given twice (also through a unit alias) or a
/// bad value. Dotted paths named in `left_to_caller` (arrays of tables a reader walks itself) are skipped.
void ReadTomlKeys(const toml::value& table, const std::string& prefix, const std::string& source, KeyValues& out,
                  const std::vector<std::string>& left_to_caller = {});

}  // namespace gouge
