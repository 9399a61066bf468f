#include "apps/shell.h"

#include <filesystem>
#include <system_error>

namespace gouge::apps {

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string SelfPath() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("gouge") : p.string();
}

}  // namespace gouge::apps
