#include "common/key_schema.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "common/input_error.h"

namespace gouge {

namespace {

constexpr std::array<const char*, 1> kLengthAliases = {"_mm"};
constexpr std::array<const char*, 2> kVelocityAliases = {"_um_per_s", "_mm_per_s"};
constexpr std::array<const char*, 2> kStressAliases = {"_mpa", "_gpa"};

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), 0);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return row[b.size()];
}

bool InRange(const KeyDecl& d, double v) {
  if (!std::isfinite(v)) return false;
  if (d.min_open ? !(v > d.min) : !(v >= d.min)) return false;
  if (d.max_open ? !(v < d.max) : !(v <= d.max)) return false;
  return true;
}

bool InChoices(const KeyDecl& d, const std::string& text) {
  const std::string choices = d.choices;
  if (choices.empty()) return true;
  std::stringstream ss(choices);
  std::string c;
  while (std::getline(ss, c, '|')) {
    if (c == text) return true;
  }
  return false;
}

std::string KnownKeysOf(std::span<const KeyDecl> keys, const std::string& table) {
  std::string out;
  for (const auto& d : keys) {
    const std::string p = d.path;
    if (p.rfind(table + ".", 0) == 0) {
      if (!out.empty()) out += ", ";
      out += p.substr(table.size() + 1);
    }
  }
  return out;
}

// A number as a declaration's default writes it.
RawValue NumberFromText(const std::string& text, const KeyDecl& d) {
  RawValue v;
  v.written = text;
  const char* begin = text.c_str();
  char* end = nullptr;
  v.number = std::strtod(begin, &end);
  if (end == begin || *end != '\0') {
    throw std::logic_error(std::string("key ") + d.path + ": default '" + text + "' is not a number");
  }
  v.type = RawValue::Type::kFloat;
  if (std::isfinite(v.number) && v.number == std::floor(v.number) && std::abs(v.number) < 9.0e15) {
    v.type = RawValue::Type::kInteger;
    v.integer = static_cast<std::int64_t>(v.number);
  }
  return v;
}

double AsNumber(const RawValue& v, bool* ok) {
  *ok = v.type == RawValue::Type::kInteger || v.type == RawValue::Type::kFloat;
  return v.number;
}

}  // namespace

std::string NumberText(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
  return std::string(buf, end);
}

std::string NumberText(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[48];
  const auto end = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits).ptr;
  return std::string(buf, end);
}

std::string AllowedText(const KeyDecl& d) {
  if (d.kind == KeyKind::kBool) return "allowed: true or false";
  if (d.kind == KeyKind::kString) {
    std::string c = d.choices;
    if (c.empty()) return "allowed: a string";
    std::replace(c.begin(), c.end(), '|', ',');
    return "allowed: one of {" + c + "}";
  }
  const std::string unit = std::string(d.unit).empty() ? "" : std::string(" ") + d.unit;
  const std::string what = d.kind == KeyKind::kInteger      ? "an integer"
                           : d.kind == KeyKind::kDoubleList ? "a list of numbers, each"
                                                            : "a number";
  return "allowed: " + what + " in " + (d.min_open ? "(" : "[") + NumberText(d.min) + ", " + NumberText(d.max) +
         (d.max_open ? ")" : "]") + unit;
}

KeyValue CheckValue(const KeyDecl& d, const RawValue& v, double factor, const std::string& where,
                    const std::string& key) {
  KeyValue p;
  p.decl = &d;
  p.written = v.written;
  p.where = where;
  auto fail = [&](const std::string& why) { throw InputError(where, key, v.written, why); };
  bool is_number = false;
  switch (d.kind) {
    case KeyKind::kBool:
      if (v.type != RawValue::Type::kBool) fail("wrong type: " + AllowedText(d));
      p.boolean = v.boolean;
      break;
    case KeyKind::kString:
      if (v.type != RawValue::Type::kString) fail("wrong type: " + AllowedText(d));
      p.text = v.text;
      if (!InChoices(d, p.text)) fail(AllowedText(d));
      break;
    case KeyKind::kInteger: {
      const double x = AsNumber(v, &is_number);
      if (!is_number || !std::isfinite(x) || x != std::floor(x)) fail("wrong type: " + AllowedText(d));
      if (!InRange(d, x)) fail(AllowedText(d));
      p.integer = v.type == RawValue::Type::kInteger ? v.integer : static_cast<std::int64_t>(x);
      p.number = x;
      break;
    }
    case KeyKind::kDouble: {
      double x = AsNumber(v, &is_number);
      if (!is_number) fail("wrong type: " + AllowedText(d));
      x *= factor;
      if (!std::isfinite(x)) fail("not a finite number: " + AllowedText(d));
      if (!InRange(d, x)) fail(AllowedText(d) + (factor != 1.0 ? " (after unit conversion)" : ""));
      p.number = x;
      break;
    }
    case KeyKind::kDoubleList:
      if (v.type != RawValue::Type::kArray || v.items.empty()) fail("wrong type: " + AllowedText(d));
      for (const auto& e : v.items) {
        double x = AsNumber(e, &is_number);
        if (!is_number) fail("wrong type: " + AllowedText(d));
        x *= factor;
        if (!InRange(d, x)) fail(AllowedText(d));
        p.list.push_back(x);
      }
      break;
  }
  return p;
}

void CheckNumber(const KeyDecl& d, double v, const std::string& where, const std::string& key) {
  const std::string name = key.empty() ? std::string(d.path) : key;
  if (!std::isfinite(v)) throw InputError(where, name, NumberText(v), "not a finite number: " + AllowedText(d));
  if (!InRange(d, v) || (d.kind == KeyKind::kInteger && v != std::floor(v))) {
    throw InputError(where, name, NumberText(v), AllowedText(d));
  }
}

KeyValue DefaultValue(const KeyDecl& d) {
  if (d.default_value == kRequired || std::string(d.default_value).empty()) {
    throw std::logic_error(std::string("key ") + d.path + " has no declared default");
  }
  const std::string text = d.default_value;
  RawValue v;
  switch (d.kind) {
    case KeyKind::kBool:
      v.type = text == "true" || text == "false" ? RawValue::Type::kBool : RawValue::Type::kOther;
      v.boolean = text == "true";
      v.written = text;
      break;
    case KeyKind::kString:
      v.type = RawValue::Type::kString;
      v.text = v.written = text;
      break;
    case KeyKind::kInteger:
    case KeyKind::kDouble:
      v = NumberFromText(text, d);
      break;
    case KeyKind::kDoubleList: {
      v.type = RawValue::Type::kArray;
      v.written = "[" + text + "]";
      std::stringstream ss(text);
      std::string item;
      while (std::getline(ss, item, ',')) {
        item.erase(0, item.find_first_not_of(' '));
        v.items.push_back(NumberFromText(item, d));
      }
      break;
    }
  }
  try {
    return CheckValue(d, v, 1.0, "(declaration)", d.path);
  } catch (const InputError& e) {
    throw std::logic_error(std::string("key ") + d.path + ": the declared default fails its own check: " + e.what());
  }
}

double UnitAliasFactor(const std::string& unit, const std::string& suffix) {
  if (unit == "m" && suffix == "_mm") return 1e-3;
  if (unit == "m/s" && suffix == "_um_per_s") return 1e-6;
  if (unit == "m/s" && suffix == "_mm_per_s") return 1e-3;
  if (unit == "Pa" && suffix == "_mpa") return 1e6;
  if (unit == "Pa" && suffix == "_gpa") return 1e9;
  return 0.0;
}

std::span<const char* const> UnitAliases(const std::string& unit) {
  if (unit == "m") return kLengthAliases;
  if (unit == "m/s") return kVelocityAliases;
  if (unit == "Pa") return kStressAliases;
  return {};
}

const KeyDecl* FindKey(std::span<const KeyDecl> keys, const std::string& path, double* factor, bool use_aliases) {
  for (const auto& d : keys) {
    if (path == d.path) {
      *factor = 1.0;
      return &d;
    }
    if (!use_aliases) continue;
    for (const char* suffix : UnitAliases(d.unit)) {
      if (path == std::string(d.path) + suffix) {
        *factor = UnitAliasFactor(d.unit, suffix);
        return &d;
      }
    }
  }
  return nullptr;
}

std::string SuggestKey(std::span<const KeyDecl> keys, const std::string& path) {
  std::string best;
  std::size_t best_d = 4;
  for (const auto& d : keys) {
    std::vector<std::string> names{d.path};
    for (const char* s : UnitAliases(d.unit)) names.push_back(std::string(d.path) + s);
    for (const auto& n : names) {
      const std::size_t e = EditDistance(path, n);
      if (e < best_d) {
        best_d = e;
        best = n;
      }
    }
  }
  return best;
}

std::string TablesOf(std::span<const KeyDecl> keys) {
  std::vector<std::string> tables;
  for (const auto& d : keys) {
    const std::string p = d.path;
    const auto dot = p.find('.');
    if (dot == std::string::npos) continue;
    const std::string t = p.substr(0, dot);
    if (std::find(tables.begin(), tables.end(), t) == tables.end()) tables.push_back(t);
  }
  std::string out;
  for (const auto& t : tables) {
    if (!out.empty()) out.append(", ");
    out.append("[").append(t).append("]");
  }
  return out;
}

void ThrowUnknownKey(std::span<const KeyDecl> keys, const std::string& path, const std::string& where,
                     const std::string& written, const std::string& shown_prefix) {
  const std::string suggestion = SuggestKey(keys, path);
  std::string allowed = "unknown key";
  if (!suggestion.empty()) allowed += "; did you mean '" + shown_prefix + suggestion + "'?";
  const auto dot = path.rfind('.');
  const std::string table = dot == std::string::npos ? std::string() : path.substr(0, dot);
  const std::string known = table.empty() ? std::string() : KnownKeysOf(keys, table);
  if (!known.empty()) {
    allowed += " Keys of [" + table + "]: " + known;
  } else {
    const std::string tables = TablesOf(keys);
    if (!tables.empty()) allowed += " Tables: " + tables;
  }
  throw InputError(where, shown_prefix + path, written, allowed);
}

const KeyDecl& DeclOf(std::span<const KeyDecl> keys, const std::string& path) {
  for (const auto& d : keys) {
    if (path == d.path) return d;
  }
  throw std::logic_error("key " + path + " is not declared");
}

void KeyValues::Add(KeyValue v, const std::string& key) {
  const std::string path = v.decl->path;
  const auto it = values_.find(path);
  if (it != values_.end()) {
    throw InputError(v.where, key, v.written,
                     "given twice (also as " + it->second.written + "); give one spelling of " + path);
  }
  values_.emplace(path, std::move(v));
}

KeyValue KeyValues::GivenOrDefault(const std::string& path) const {
  const auto it = values_.find(path);
  if (it != values_.end()) return it->second;
  return DefaultValue(DeclOf(keys_, path));
}

double KeyValues::Number(const std::string& path) const { return GivenOrDefault(path).number; }
std::int64_t KeyValues::Integer(const std::string& path) const { return GivenOrDefault(path).integer; }
bool KeyValues::Bool(const std::string& path) const { return GivenOrDefault(path).boolean; }
std::string KeyValues::Text(const std::string& path) const { return GivenOrDefault(path).text; }

double KeyValues::NumberOr(const std::string& path, double derived) const {
  const auto it = values_.find(path);
  return it != values_.end() ? it->second.number : derived;
}

void KeyValues::CheckRequired(const std::string& source) const {
  for (const auto& d : keys_) {
    if (d.default_value == kRequired && !Has(d.path)) {
      throw InputError(source, d.path, "(missing)", "required; " + AllowedText(d));
    }
  }
}

}  // namespace gouge
