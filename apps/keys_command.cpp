// `gouge keys`: every scene key with its unit, range, effect and help (the schema of scene_schema.cpp).
#include <cmath>
#include <cstdio>
#include <string>

#include "apps/commands.h"
#include "dem/scene_schema.h"

namespace gouge::apps {

namespace {
void Print(const KeyDecl& d) {
  std::string range;
  if (d.kind == KeyKind::kBool) {
    range = "true|false";
  } else if (d.kind == KeyKind::kString) {
    range = d.choices;
  } else {
    auto num = [](double v) {
      if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
      char b[32];
      std::snprintf(b, sizeof b, "%g", v);
      return std::string(b);
    };
    range = std::string(d.min_open ? "(" : "[") + num(d.min) + ", " + num(d.max) + (d.max_open ? ")" : "]");
  }
  std::string aliases;
  for (const char* s : UnitAliases(d.unit)) aliases += std::string(aliases.empty() ? "" : ", ") + d.path + s;
  std::string help = d.help;
  if (d.default_value == kRequired) {
    help += "; required";
  } else if (!std::string(d.default_value).empty()) {
    help += std::string("; default ") + d.default_value;
  }
  std::printf("%-30s %-7s %-15s %-20s %s%s%s\n", d.path, d.unit, range.c_str(),
              std::string(d.needs).empty() ? "" : (std::string("needs ") + d.needs).c_str(), help.c_str(),
              aliases.empty() ? "" : "; also ", aliases.c_str());
}
}  // namespace

void AddKeysCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("keys", "list every scene key with unit, allowed range, effect and help");
  cmd->callback([] {
    std::printf("%-30s %-7s %-15s %-20s %s\n", "key", "unit", "allowed", "effect", "meaning");
    for (const auto& d : dem::SceneKeys()) Print(d);
    std::printf("\n[[stages]] entries (stages.X below is X inside each entry; 'needs shear/compress' = that stage type):\n");
    for (const auto& d : dem::StageKeys()) Print(d);
  });
}

}  // namespace gouge::apps
