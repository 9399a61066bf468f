#include "dem/run_identity.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

namespace gouge::dem {

std::uint64_t HashText(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::uint64_t NewRunId() {
  std::random_device device;
  const std::uint64_t a = device(), b = device();
  const auto now = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  return ((a << 32) ^ b ^ now) | 1;
}

std::string RunIdText(std::uint64_t id) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(id));
  return buf;
}

std::uint64_t ReadRunIdFile(const std::string& run_dir) {
  std::ifstream in(std::filesystem::path(run_dir) / kRunIdFile);
  std::string text;
  if (!(in >> text) || text.size() != 16) return 0;
  char* end = nullptr;
  const unsigned long long id = std::strtoull(text.c_str(), &end, 16);
  return *end == '\0' ? static_cast<std::uint64_t>(id) : 0;
}

}  // namespace gouge::dem
