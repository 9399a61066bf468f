#include "study/study_file.h"
#include "common/toml_input.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "dem/preflight.h"
#include "dem/scene.h"
#include "common/input_error.h"
#include "common/input_limits.h"

namespace gouge::study {

namespace {

namespace fs = std::filesystem;

std::string Where(const std::string& source, const toml::value& v) {
  const auto loc = v.location();
  return loc.line() == 0 ? source : source + ":" + std::to_string(loc.line());
}

void OnlyKeys(const toml::value& table, const std::string& source, const std::string& prefix,
              const std::set<std::string>& allowed) {
  for (const auto& [k, v] : table.as_table()) {
    if (allowed.count(k)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw InputError(Where(source, v), prefix + k, ValueText(v), "unknown key; keys here: " + list);
  }
}

const toml::value* Find(const toml::value& table, const std::string& key) {
  const auto& t = table.as_table();
  const auto it = t.find(key);
  return it == t.end() ? nullptr : &it->second;
}

std::string String(const toml::value& table, const std::string& key, const std::string& source,
                   const std::string& prefix, bool required, const std::string& dflt = "") {
  const toml::value* v = Find(table, key);
  if (v == nullptr) {
    if (required) throw InputError(source, prefix + key, "(missing)", "required: a string");
    return dflt;
  }
  if (!v->is_string() || v->as_string().str.empty()) {
    throw InputError(Where(source, *v), prefix + key, ValueText(*v), "a non-empty string");
  }
  return v->as_string().str;
}

std::vector<std::int64_t> Seeds(const toml::value& v, const std::string& source, const std::string& key) {
  if (!v.is_array() || v.as_array().empty()) {
    throw InputError(Where(source, v), key, ValueText(v), "a non-empty array of distinct integers >= 0");
  }
  std::vector<std::int64_t> seeds;
  std::set<std::int64_t> seen;
  for (const auto& e : v.as_array()) {
    if (!e.is_integer() || e.as_integer() < 0 || !seen.insert(e.as_integer()).second) {
      throw InputError(Where(source, e), key, ValueText(v), "a non-empty array of distinct integers >= 0");
    }
    seeds.push_back(e.as_integer());
  }
  return seeds;
}

std::vector<Override> Overrides(const toml::value& v, const std::string& source, const std::string& key) {
  if (!v.is_table()) throw InputError(Where(source, v), key, ValueText(v), "a table of \"scene.key\" = value");
  std::vector<Override> out;
  for (const auto& [k, x] : v.as_table()) {
    if (x.is_table()) {
      throw InputError(Where(source, x), key + ".\"" + k + "\"", ValueText(x),
                       "a value; write dotted scene keys in quotes: \"material.friction\" = 0.5");
    }
    if (k == "scene.seed") {
      throw InputError(Where(source, x), key + ".\"" + k + "\"", ValueText(x), "seeds are given by [study] seeds");
    }
    CheckOverrideKey(k, Where(source, x) + ": " + key);
    out.push_back({k, x});
  }
  return out;
}

// Filesystem- and id-safe spelling of a value.
std::string Safe(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '-' || c == '+' || c == '_' || c == '=';
    if (ok) out += c;
    else if (c == ',' || c == ' ') { if (!out.empty() && out.back() != '-') out += '-'; }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? std::string("x") : out;
}

Axis ReadAxis(const toml::value& v, const std::string& source, const std::string& prefix) {
  if (!v.is_table()) throw InputError(Where(source, v), prefix, ValueText(v), "a table with label and key/values or points");
  OnlyKeys(v, source, prefix + ".", {"label", "key", "values", "names", "points"});
  Axis a;
  a.label = Safe(String(v, "label", source, prefix + ".", true));
  const toml::value* key = Find(v, "key");
  const toml::value* values = Find(v, "values");
  const toml::value* points = Find(v, "points");
  if ((key != nullptr || values != nullptr) == (points != nullptr)) {
    throw InputError(Where(source, v), prefix, a.label, "either key = \"...\" with values = [...], or points = [...]");
  }
  if (points == nullptr) {
    if (key == nullptr || values == nullptr) {
      throw InputError(Where(source, v), prefix + (key == nullptr ? ".key" : ".values"), "(missing)",
                       "an axis needs both key and values");
    }
    const std::string k = String(v, "key", source, prefix + ".", true);
    if (k == "scene.seed") throw InputError(Where(source, *key), prefix + ".key", k, "seeds are given by [study] seeds");
    CheckOverrideKey(k, Where(source, *key) + ": " + prefix + ".key");
    if (!values->is_array() || values->as_array().empty()) {
      throw InputError(Where(source, *values), prefix + ".values", ValueText(*values), "a non-empty array");
    }
    std::vector<std::string> names;
    if (const toml::value* n = Find(v, "names")) {
      if (!n->is_array() || n->as_array().size() != values->as_array().size()) {
        throw InputError(Where(source, *n), prefix + ".names", ValueText(*n), "one string per value");
      }
      for (const auto& e : n->as_array()) {
        if (!e.is_string()) throw InputError(Where(source, e), prefix + ".names", ValueText(e), "strings");
        names.push_back(e.as_string().str);
      }
    }
    a.keys = {k};
    for (std::size_t i = 0; i < values->as_array().size(); ++i) {
      const toml::value& x = values->as_array()[i];
      AxisPoint p;
      p.name = Safe(names.empty() ? ValueText(x) : names[i]);
      p.overrides = {{k, x}};
      p.numeric = x.is_integer() || x.is_floating();
      if (p.numeric) p.value = x.is_integer() ? static_cast<double>(x.as_integer()) : x.as_floating();
      a.points.push_back(p);
    }
  } else {
    if (Find(v, "names")) throw InputError(Where(source, v), prefix + ".names", "", "points carry their own name");
    if (!points->is_array() || points->as_array().empty()) {
      throw InputError(Where(source, *points), prefix + ".points", ValueText(*points), "a non-empty array of tables");
    }
    std::set<std::string> keys;
    for (std::size_t i = 0; i < points->as_array().size(); ++i) {
      const toml::value& pt = points->as_array()[i];
      const std::string pp = prefix + ".points[" + std::to_string(i) + "]";
      if (!pt.is_table()) throw InputError(Where(source, pt), pp, ValueText(pt), "a table { name = ..., \"key\" = value }");
      AxisPoint p;
      p.name = Safe(String(pt, "name", source, pp + ".", true));
      toml::value rest = pt;
      rest.as_table().erase("name");
      p.overrides = Overrides(rest, source, pp);
      if (p.overrides.empty()) throw InputError(Where(source, pt), pp, p.name, "at least one \"scene.key\" = value");
      for (const auto& o : p.overrides) keys.insert(o.first);
      a.points.push_back(p);
    }
    a.keys.assign(keys.begin(), keys.end());
  }
  std::set<std::string> names;
  for (const auto& p : a.points) {
    if (!names.insert(p.name).second) {
      throw InputError(Where(source, v), prefix, p.name, "distinct point names (values) on one axis");
    }
  }
  return a;
}

std::vector<Axis> ReadAxes(const toml::value& v, const std::string& source, const std::string& prefix) {
  if (!v.is_array()) throw InputError(Where(source, v), prefix, ValueText(v), "an array of tables ([[axes]])");
  std::vector<Axis> axes;
  std::set<std::string> labels, keys;
  for (std::size_t i = 0; i < v.as_array().size(); ++i) {
    axes.push_back(ReadAxis(v.as_array()[i], source, prefix + "[" + std::to_string(i) + "]"));
    if (!labels.insert(axes.back().label).second) {
      throw InputError(Where(source, v.as_array()[i]), prefix + "[" + std::to_string(i) + "].label", axes.back().label,
                       "a label used by one axis only");
    }
    for (const auto& k : axes.back().keys) {
      if (!keys.insert(k).second) {
        throw InputError(Where(source, v.as_array()[i]), prefix + "[" + std::to_string(i) + "]", k,
                         "a scene key swept by one axis only");
      }
    }
  }
  return axes;
}

}  // namespace

Study ParseStudyFile(const std::string& path) {
  Study s;
  s.source = path;
  if (!fs::is_regular_file(path)) throw InputError(path, "", "", "an existing study file (TOML)");
  const toml::value root = ParseTomlFile(path);
  OnlyKeys(root, path, "", {"study", "overrides", "axes", "sets"});
  const toml::value* st = Find(root, "study");
  if (st == nullptr || !st->is_table()) throw InputError(path, "study", "(missing)", "a [study] table with base = \"scene.toml\"");
  OnlyKeys(*st, path, "study.", {"name", "description", "base", "seeds", "homogenize"});
  s.name = Safe(String(*st, "name", path, "study.", false, fs::path(path).stem().string()));
  s.description = String(*st, "description", path, "study.", false);
  const std::string base = String(*st, "base", path, "study.", true);
  const fs::path base_path = fs::path(base).is_absolute() ? fs::path(base) : fs::path(path).parent_path() / base;
  s.base_path = base_path.lexically_normal().string();
  {
    std::ifstream in(s.base_path, std::ios::binary);
    if (!in) throw InputError(Where(path, *Find(*st, "base")), "study.base", base, "an existing scene file (relative to the study file)");
    s.base_text = ReadBoundedFile(s.base_path, kMaxTomlBytes, "a readable scene file (TOML)");
  }
  const dem::Scene base_scene = dem::ParseSceneText(s.base_text, s.base_path);
  if (const toml::value* h = Find(*st, "homogenize")) {
    if (!h->is_boolean()) throw InputError(Where(path, *h), "study.homogenize", ValueText(*h), "true or false");
    s.homogenize = h->as_boolean();
  }
  std::vector<std::int64_t> seeds = {static_cast<std::int64_t>(base_scene.seed)};
  if (const toml::value* v = Find(*st, "seeds")) seeds = Seeds(*v, path, "study.seeds");
  std::vector<Override> common;
  if (const toml::value* v = Find(root, "overrides")) common = Overrides(*v, path, "overrides");

  const toml::value* axes = Find(root, "axes");
  const toml::value* sets = Find(root, "sets");
  if (axes != nullptr && sets != nullptr) {
    throw InputError(Where(path, *axes), "axes", "", "either top-level [[axes]] (one set) or [[sets]] with [[sets.axes]], not both");
  }
  if (sets == nullptr) {
    ParameterSet p;
    p.name = s.name;
    p.overrides = common;
    if (axes != nullptr) p.axes = ReadAxes(*axes, path, "axes");
    p.seeds = seeds;
    s.sets.push_back(p);
  } else {
    if (!sets->is_array() || sets->as_array().empty()) {
      throw InputError(Where(path, *sets), "sets", ValueText(*sets), "a non-empty array of tables ([[sets]])");
    }
    std::set<std::string> names;
    for (std::size_t i = 0; i < sets->as_array().size(); ++i) {
      const toml::value& t = sets->as_array()[i];
      const std::string prefix = "sets[" + std::to_string(i) + "]";
      if (!t.is_table()) throw InputError(Where(path, t), prefix, ValueText(t), "a table");
      OnlyKeys(t, path, prefix + ".", {"name", "overrides", "axes", "seeds"});
      ParameterSet p;
      p.name = Safe(String(t, "name", path, prefix + ".", true));
      if (!names.insert(p.name).second) throw InputError(Where(path, t), prefix + ".name", p.name, "a set name used once");
      p.overrides = common;
      if (const toml::value* v = Find(t, "overrides")) {
        for (auto& o : Overrides(*v, path, prefix + ".overrides")) p.overrides.push_back(o);
      }
      if (const toml::value* v = Find(t, "axes")) p.axes = ReadAxes(*v, path, prefix + ".axes");
      p.seeds = seeds;
      if (const toml::value* v = Find(t, "seeds")) p.seeds = Seeds(*v, path, prefix + ".seeds");
      s.sets.push_back(p);
    }
  }
  // The number of runs, before a single one is planned: the product of each set's axis lengths and
  // seeds, in floating point so that no study overflows the count.
  double runs = 0.0;
  for (const auto& set : s.sets) {
    double n = static_cast<double>(set.seeds.size());
    for (const auto& a : set.axes) n *= static_cast<double>(a.points.size());
    runs += n;
  }
  if (runs > static_cast<double>(kMaxStudyRuns)) {
    char n[32];
    std::snprintf(n, sizeof n, "%.6g", runs);
    throw InputError(path, "axes", std::string(n) + " runs",
                     "at most " + std::to_string(kMaxStudyRuns) +
                         " runs per study (sets x axis points x seeds): split it into several studies");
  }
  // Every run's scene must parse: the whole study is checked before anything runs.
  (void)MakePlan(s, "study-check");
  return s;
}

StudyPlan MakePlan(const Study& study, const std::string& out_dir) {
  StudyPlan plan;
  std::map<std::string, std::size_t> by_scene;  // resolved scene (source blanked) -> job
  for (std::size_t si = 0; si < study.sets.size(); ++si) {
    const ParameterSet& set = study.sets[si];
    std::vector<std::size_t> idx(set.axes.size(), 0);
    while (true) {
      for (std::int64_t seed : set.seeds) {
        StudyRun run;
        run.set = si;
        run.point = idx;
        run.seed = seed;
        std::vector<Override> o = set.overrides;
        std::string id = study.sets.size() > 1 ? set.name : "";
        for (std::size_t a = 0; a < set.axes.size(); ++a) {
          const AxisPoint& p = set.axes[a].points[idx[a]];
          for (const auto& x : p.overrides) o.push_back(x);
          if (!id.empty()) id += "_";
          id += set.axes[a].label;
          id += "=";
          id += p.name;
        }
        o.push_back({"scene.seed", toml::value(seed)});
        if (!id.empty()) id += "_";
        id += "seed=";
        id += std::to_string(seed);
        const std::string source = study.source + ": run " + id;
        const std::string text = ApplyOverrides(study.base_text, study.base_path, o, source);
        dem::Scene resolved = dem::ParseSceneText(text, source);
        dem::CheckRunnable(resolved);
        resolved.source.clear();
        resolved.name.clear();
        const std::string key = dem::ResolvedSceneToml(resolved);
        const auto it = by_scene.find(key);
        if (it != by_scene.end()) {
          run.job = it->second;
        } else {
          RunJob job;
          job.id = id;
          job.dir = (fs::path(out_dir) / "runs" / id).string();
          job.scene_text = text;
          job.source = source;
          job.homogenize = study.homogenize;
          run.job = plan.jobs.size();
          by_scene[key] = run.job;
          plan.jobs.push_back(job);
        }
        plan.runs.push_back(run);
      }
      // next point of the Cartesian product (last axis fastest)
      std::size_t a = set.axes.size();
      while (a > 0) {
        --a;
        if (++idx[a] < set.axes[a].points.size()) break;
        idx[a] = 0;
        if (a == 0) { a = static_cast<std::size_t>(-1); break; }
      }
      if (set.axes.empty() || a == static_cast<std::size_t>(-1)) break;
    }
  }
  return plan;
}

}  // namespace gouge::study
