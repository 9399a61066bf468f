#include "common/toml_keys.h"

#include <algorithm>
#include <sstream>

#include "common/input_error.h"

namespace gouge {

std::string WhereInToml(const std::string& source, const toml::value& v) {
  const auto loc = v.location();
  if (loc.line() == 0) return source;
  return source + ":" + std::to_string(loc.line());
}

std::string WrittenToml(const toml::value& v) {
  if (v.is_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.as_array().size(); ++i) out += (i ? ", " : "") + WrittenToml(v.as_array()[i]);
    return out + "]";
  }
  std::ostringstream s;
  s << v;
  std::string out = s.str();
  std::replace(out.begin(), out.end(), '\n', ' ');
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

RawValue RawFromToml(const toml::value& v) {
  RawValue r;
  r.written = WrittenToml(v);
  if (v.is_integer()) {
    r.type = RawValue::Type::kInteger;
    r.integer = v.as_integer();
    r.number = static_cast<double>(r.integer);
  } else if (v.is_floating()) {
    r.type = RawValue::Type::kFloat;
    r.number = v.as_floating();
  } else if (v.is_boolean()) {
    r.type = RawValue::Type::kBool;
    r.boolean = v.as_boolean();
  } else if (v.is_string()) {
    r.type = RawValue::Type::kString;
    r.text = v.as_string().str;
  } else if (v.is_array()) {
    r.type = RawValue::Type::kArray;
    for (const auto& e : v.as_array()) r.items.push_back(RawFromToml(e));
  }
  return r;
}

void ReadTomlKeys(const toml::value& table, const std::string& prefix, const std::string& source, KeyValues& out,
                  const std::vector<std::string>& left_to_caller) {
  for (const auto& [key, value] : table.as_table()) {
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (std::find(left_to_caller.begin(), left_to_caller.end(), path) != left_to_caller.end()) continue;
    if (value.is_table()) {
      ReadTomlKeys(value, path, source, out, left_to_caller);
      continue;
    }
    double factor = 1.0;
    const KeyDecl* d = FindKey(out.keys(), path, &factor);
    if (d == nullptr) ThrowUnknownKey(out.keys(), path, WhereInToml(source, value), WrittenToml(value));
    out.Add(CheckValue(*d, RawFromToml(value), factor, WhereInToml(source, value), path), path);
  }
}

}  // namespace gouge
