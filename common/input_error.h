// The one exception type for input and setup errors: a scene, a study, a params.json, a run folder, the
// command line.
// It names where the problem came from (file), the key or argument, the offending value and what is
// allowed; `gouge` prints it on one line and exits with code 2.
#pragma once

#include <stdexcept>
#include <string>

namespace gouge {

class InputError : public std::runtime_error {
 public:
  /// source: file or command line; key: dotted scene key or argument; value: as the user wrote it;
  /// allowed: the allowed range or set, or what to change.
  InputError(std::string source, std::string key, std::string value, std::string allowed);

  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string source_, key_, value_, allowed_;
};

}  // namespace gouge
