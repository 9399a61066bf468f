#include "common/input_error.h"

namespace gouge {

namespace {
std::string Compose(const std::string& source, const std::string& key, const std::string& value,
                    const std::string& allowed) {
  std::string msg = source.empty() ? std::string("input") : source;
  if (!key.empty()) msg += ": " + key;
  if (!value.empty()) msg += " = " + value;
  if (!allowed.empty()) msg += ": " + allowed;
  return msg;
}
}  // namespace

InputError::InputError(std::string source, std::string key, std::string value, std::string allowed)
    : std::runtime_error(Compose(source, key, value, allowed)),
      source_(std::move(source)),
      key_(std::move(key)),
      value_(std::move(value)),
      allowed_(std::move(allowed)) {}

}  // namespace gouge
