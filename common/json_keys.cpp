#include "common/json_keys.h"

namespace gouge {

RawValue RawFromJson(const nlohmann::json& v) {
  RawValue r;
  if (v.is_number_integer()) {
    r.type = RawValue::Type::kInteger;
    r.number = v.get<double>();
    r.integer = v.is_number_unsigned() ? static_cast<std::int64_t>(v.get<std::uint64_t>()) : v.get<std::int64_t>();
  } else if (v.is_number()) {
    r.type = RawValue::Type::kFloat;
    r.number = v.get<double>();
  } else if (v.is_boolean()) {
    r.type = RawValue::Type::kBool;
    r.boolean = v.get<bool>();
  } else if (v.is_string()) {
    r.type = RawValue::Type::kString;
    r.text = v.get<std::string>();
  } else if (v.is_array()) {
    r.type = RawValue::Type::kArray;
    for (const auto& e : v) r.items.push_back(RawFromJson(e));
  }
  r.written = v.is_number() ? NumberText(r.number) : v.dump();
  return r;
}

}  // namespace gouge
