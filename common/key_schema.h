// Declared keys of gouge's input files (the scene, the cosserat solver settings, params.json): each key
// written once with its type, SI unit, allowed range or set, default and help, and the one check of a
// value against its declaration. A reader turns what its file format holds into a RawValue, asks
// FindKey for the declaration (unknown keys: ThrowUnknownKey) and CheckValue for the checked value;
// every refusal is one InputError naming the file, the key, the value and what is allowed.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace gouge {

enum class KeyKind { kDouble, kInteger, kBool, kString, kDoubleList };

/// The default_value of a key the file must give.
inline constexpr const char* kRequired = nullptr;

struct KeyDecl {
  const char* path;    ///< dotted key, e.g. "material.youngs_modulus"
  KeyKind kind;
  const char* unit;    ///< SI unit of the value ("" if dimensionless)
  double min;          ///< allowed range (numbers, and every list element)
  double max;
  bool min_open;       ///< true: min itself is not allowed
  bool max_open;
  const char* choices; ///< strings: allowed values separated by '|' ("" = any string)
  /// The value when the key is absent, as a file would write it ("0.01", "true", "explicit", "0.1, 0.5"
  /// for a list); "" when the reader derives it from other keys (the help says how) or the key is
  /// optional; kRequired when the file must give it.
  const char* default_value;
  const char* needs;   ///< "" or a condition the file's reader checks (a scene: the effects.* flag or stage type)
  const char* help;
};

/// A value as an input file holds it, before it is checked (the TOML and JSON readers build it).
struct RawValue {
  enum class Type { kInteger, kFloat, kBool, kString, kArray, kOther };
  Type type = Type::kOther;
  double number = 0.0;          ///< kInteger and kFloat
  std::int64_t integer = 0;     ///< kInteger
  bool boolean = false;         ///< kBool
  std::string text;             ///< kString
  std::vector<RawValue> items;  ///< kArray
  std::string written;          ///< as the user wrote it, on one line (for messages)
};

/// A value checked against its declaration, in SI units.
struct KeyValue {
  const KeyDecl* decl = nullptr;
  double number = 0.0;       ///< kDouble, kInteger
  std::int64_t integer = 0;  ///< kInteger
  bool boolean = false;      ///< kBool
  std::string text;          ///< kString
  std::vector<double> list;  ///< kDoubleList
  std::string written;       ///< as the user wrote it ("(default)" for a declared default)
  std::string where;         ///< "file:line", or the file
};

/// What is allowed, for messages: "allowed: a number in (0, inf) m", "allowed: one of {a,b}".
std::string AllowedText(const KeyDecl& d);
/// A number in its shortest form that reads back to the same double ("0.01", "9e+15", "inf").
std::string NumberText(double v);
/// A number to `digits` significant digits, as printf's %.<digits>g writes it ("0.0250103", "1e+308",
/// "inf", "nan"): the figures quoted in messages.
std::string NumberText(double v, int digits);

/// Checks `v` against `d` and converts it to SI (`factor`: the unit alias's factor to SI, 1 for the
/// key itself). Throws InputError(where, key, v.written, why) on a wrong type, a value out of range or
/// not in the set, or a non-finite number.
KeyValue CheckValue(const KeyDecl& d, const RawValue& v, double factor, const std::string& where,
                    const std::string& key);
/// Checks a number that did not come from a file as written (a command-line override, a computed
/// setting) against `d`'s range; `key` defaults to d.path.
void CheckNumber(const KeyDecl& d, double v, const std::string& where, const std::string& key = "");
/// The declared default of `d` as a checked value. Throws std::logic_error if `d` has none or if the
/// declaration's own default fails its check (a bug in the table, caught by the tests).
KeyValue DefaultValue(const KeyDecl& d);

/// Alternative spellings with an explicit unit: key_mm for m, key_um_per_s / key_mm_per_s for m/s,
/// key_mpa / key_gpa for Pa. Returns the factor to SI, or 0 if `suffix` does not fit `unit`.
double UnitAliasFactor(const std::string& unit, const std::string& suffix);
/// The suffixes accepted for a unit, e.g. {"_mm"} for "m".
std::span<const char* const> UnitAliases(const std::string& unit);

/// The declaration of `path` in `keys`, also through a unit alias (then *factor is the alias's factor
/// to SI, else 1); nullptr if there is none. With use_aliases false only the declared paths match.
const KeyDecl* FindKey(std::span<const KeyDecl> keys, const std::string& path, double* factor,
                       bool use_aliases = true);
/// The declared path (or alias) closest to `path` within an edit distance of 3, or "".
std::string SuggestKey(std::span<const KeyDecl> keys, const std::string& path);
/// The tables of `keys` in declaration order, as "[scene], [effects], ..." ("" for keys without a table).
std::string TablesOf(std::span<const KeyDecl> keys);
/// Throws InputError(where, path, written, "unknown key; did you mean '...'? Keys of [table]: ...")
/// (the tables of `keys` instead when the table is not one of them).
/// `shown_prefix` goes before the path in the error's key and suggestion (params.json: "parameters.").
[[noreturn]] void ThrowUnknownKey(std::span<const KeyDecl> keys, const std::string& path,
                                  const std::string& where, const std::string& written,
                                  const std::string& shown_prefix = "");

/// The checked values of one file (or one table of it), by declared path, with the declarations they
/// were checked against.
class KeyValues {
 public:
  explicit KeyValues(std::span<const KeyDecl> keys) : keys_(keys) {}
  std::span<const KeyDecl> keys() const { return keys_; }

  /// Adds a value (its decl must be one of keys()); a key given twice, also through another spelling,
  /// is an InputError naming `key`, the spelling of this one.
  void Add(KeyValue v, const std::string& key);
  bool Has(const std::string& path) const { return values_.count(path) != 0; }
  /// The value given in the file (must be present).
  const KeyValue& At(const std::string& path) const { return values_.at(path); }
  /// The value given, or else the declared default (std::logic_error if the key has none).
  double Number(const std::string& path) const;
  std::int64_t Integer(const std::string& path) const;
  bool Bool(const std::string& path) const;
  std::string Text(const std::string& path) const;
  /// The value given, or else `derived`, for a key whose default the reader computes.
  double NumberOr(const std::string& path, double derived) const;
  /// Throws InputError(source, path, "(missing)", "required; allowed: ...") for the first key declared
  /// kRequired that is absent.
  void CheckRequired(const std::string& source) const;

 private:
  KeyValue GivenOrDefault(const std::string& path) const;
  std::span<const KeyDecl> keys_;
  std::map<std::string, KeyValue> values_;
};

/// The declaration of `path` in `keys` (std::logic_error if it is not declared: a reader asking for a
/// key its own table lacks).
const KeyDecl& DeclOf(std::span<const KeyDecl> keys, const std::string& path);

}  // namespace gouge
