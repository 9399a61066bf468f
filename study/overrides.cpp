#include "study/overrides.h"
#include "common/toml_input.h"

#include <charconv>
#include <map>
#include <set>
#include <sstream>

#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/scene_schema.h"

namespace gouge::study {

namespace {

// Where an override key lands in the TOML document.
struct Target {
  bool stage = false;
  std::size_t stage_index = 0;
  std::string table;           // top-level table ("material"); "stages" for a stage key
  std::string leaf;            // the spelling to write ("velocity_um_per_s")
  std::vector<std::string> spellings;  // every spelling of the key (canonical and unit-suffixed)
  const KeyDecl* decl = nullptr;
};

std::vector<std::string> Split(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::stringstream ss(key);
  while (std::getline(ss, part, '.')) parts.push_back(part);
  if (!key.empty() && key.back() == '.') parts.push_back("");
  return parts;
}

std::string KnownTables() {
  std::set<std::string> tables;
  for (const auto& d : dem::SceneKeys()) {
    const std::string p = d.path;
    tables.insert(p.substr(0, p.find('.')));
  }
  std::string out;
  for (const auto& t : tables) out += (out.empty() ? "" : ", ") + t + ".KEY";
  return out + ", stages.INDEX.KEY (see `gouge keys`)";
}

Target Resolve(const std::string& key, const std::string& source) {
  const std::vector<std::string> parts = Split(key);
  Target t;
  std::string path;
  std::span<const KeyDecl> decls;
  if (!parts.empty() && parts[0] == "stages") {
    std::size_t idx = 0;
    const bool index_ok = parts.size() == 3 && !parts[1].empty() &&
                          std::from_chars(parts[1].data(), parts[1].data() + parts[1].size(), idx).ptr ==
                              parts[1].data() + parts[1].size();
    if (!index_ok) {
      throw InputError(source, key, "", "a stage key is addressed as stages.INDEX.KEY with a 0-based INDEX of "
                                        "the base scene's [[stages]], e.g. stages.1.velocity_um_per_s");
    }
    t.stage = true;
    t.stage_index = idx;
    t.table = "stages";
    path = "stages." + parts[2];
    t.leaf = parts[2];
    decls = dem::StageKeys();
  } else {
    if (parts.size() != 2 || parts[0].empty() || parts[1].empty()) {
      throw InputError(source, key, "", "a dotted scene key TABLE.KEY: " + KnownTables());
    }
    t.table = parts[0];
    t.leaf = parts[1];
    path = key;
    decls = dem::SceneKeys();
  }
  for (const auto& d : decls) {
    const std::string p = d.path;
    bool match = p == path;
    for (const char* alias : UnitAliases(d.unit)) match = match || path == p + alias;
    if (!match) continue;
    t.decl = &d;
    const std::string canonical = p.substr(p.rfind('.') + 1);
    t.spellings.push_back(canonical);
    for (const char* alias : UnitAliases(d.unit)) t.spellings.push_back(canonical + alias);
    return t;
  }
  throw InputError(source, key, "", "not a scene key: " + KnownTables());
}

bool IsNumber(const toml::value& v) { return v.is_integer() || v.is_floating(); }
double Number(const toml::value& v) {
  return v.is_integer() ? static_cast<double>(v.as_integer()) : v.as_floating();
}

void EraseSpellings(toml::value& table, const std::vector<std::string>& spellings) {
  if (!table.is_table()) return;
  for (const auto& s : spellings) table.as_table().erase(s);
}

toml::value& TableOf(toml::value& root, const std::string& name) {
  auto& top = root.as_table();
  if (top.count(name) == 0 || !top.at(name).is_table()) top[name] = toml::table{};
  return top.at(name);
}

// effects.<effect> = false and every key of the effect removed; the rolling dashpot goes with the spring.
void DisableEffect(toml::value& root, const std::string& effect) {
  TableOf(root, "effects").as_table()[effect] = false;
  for (const auto& d : dem::SceneKeys()) {
    if (effect != d.needs) continue;
    const std::string p = d.path;
    const std::string table = p.substr(0, p.find('.'));
    const std::string canonical = p.substr(p.find('.') + 1);
    if (root.as_table().count(table) == 0) continue;
    std::vector<std::string> spellings = {canonical};
    for (const char* alias : UnitAliases(d.unit)) spellings.push_back(canonical + alias);
    EraseSpellings(root.as_table().at(table), spellings);
  }
  if (effect == "rolling_resistance") DisableEffect(root, "rolling_damping");
}

}  // namespace

void CheckOverrideKey(const std::string& key, const std::string& source) { (void)Resolve(key, source); }

std::string ValueText(const toml::value& v) {
  if (v.is_integer()) return std::to_string(v.as_integer());
  if (v.is_floating()) {
    char buf[32];
    const auto end = std::to_chars(buf, buf + sizeof buf, v.as_floating()).ptr;
    return std::string(buf, end);
  }
  if (v.is_boolean()) return v.as_boolean() ? "true" : "false";
  if (v.is_string()) return v.as_string().str;
  if (v.is_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.as_array().size(); ++i) out += (i ? ", " : "") + ValueText(v.as_array()[i]);
    return out + "]";
  }
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string ApplyOverrides(const std::string& base_text, const std::string& base_source,
                           const std::vector<Override>& overrides, const std::string& override_source) {
  const std::string osource = override_source.empty() ? base_source : override_source;
  toml::value root = ParseTomlText(base_text, base_source);
  if (!root.is_table()) throw InputError(base_source, "(document)", "", "a TOML table is expected");

  // Values first, effects after, so that the order of the overrides does not matter for the effects.
  std::vector<std::pair<std::string, bool>> effect_states;  // (effect, on)
  for (const auto& [key, value] : overrides) {
    const Target t = Resolve(key, osource);
    if (t.stage) {
      auto& top = root.as_table();
      const std::size_t n = top.count("stages") && top.at("stages").is_array() ? top.at("stages").as_array().size() : 0;
      if (t.stage_index >= n) {
        throw InputError(osource, key, ValueText(value),
                         "a stage index of the base scene " + base_source + " (0.." +
                             (n == 0 ? std::string("none: it has no [[stages]]") : std::to_string(n - 1)) + ")");
      }
      toml::value& entry = top.at("stages").as_array()[t.stage_index];
      EraseSpellings(entry, t.spellings);
      entry.as_table()[t.leaf] = value;
      continue;
    }
    toml::value& table = TableOf(root, t.table);
    EraseSpellings(table, t.spellings);
    table.as_table()[t.leaf] = value;
    // VTK off: its spacing goes too (the parser rejects output.vtk_strain without output.vtk)
    if (key == "output.vtk" && value.is_boolean() && !value.as_boolean()) table.as_table().erase("vtk_strain");
    const std::string effect = t.decl->needs;
    if (!effect.empty() && IsNumber(value)) {
      const bool zero_means_off = t.decl->min == 0.0 && t.decl->min_open;
      effect_states.push_back({effect, !(zero_means_off && Number(value) == 0.0)});
    }
  }
  // the last value given for an effect's key decides; "off" wins over dependent effects' "on"
  std::map<std::string, bool> final_state;
  for (const auto& [effect, on] : effect_states) final_state[effect] = on;
  for (const auto& [effect, on] : final_state) {
    if (on) TableOf(root, "effects").as_table()[effect] = true;
  }
  for (const auto& [effect, on] : final_state) {
    if (!on) DisableEffect(root, effect);
  }
  const std::string text = toml::format(root);
  std::string keys;
  for (const auto& o : overrides) keys += (keys.empty() ? "" : ", ") + o.first;
  dem::ParseSceneText(text, osource + " (overrides " + keys + " on " + base_source + ")");
  return text;
}

}  // namespace gouge::study
