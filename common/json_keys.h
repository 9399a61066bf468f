// A JSON value (nlohmann::json) in the format-neutral form that common/key_schema.h checks, for the
// readers of params.json.
#pragma once

#include <nlohmann/json.hpp>

#include "common/key_schema.h"

namespace gouge {

/// Numbers, booleans, strings and arrays map to their RawValue types (objects and null to kOther);
/// `written` is the number's shortest form (NumberText) or the JSON text.
RawValue RawFromJson(const nlohmann::json& v);

}  // namespace gouge
