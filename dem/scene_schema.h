// Every scene key, declared once with its type, SI unit, range, the effect it belongs to and help text
// (in the manner of deal.II's declare_entry). The parser (scene.cpp) rejects anything else.
#pragma once

#include <span>
#include <string>

namespace gouge::dem {

enum class KeyKind { kDouble, kInteger, kBool, kString, kDoubleList };

struct KeyDecl {
  const char* path;      ///< dotted key, e.g. "material.youngs_modulus"; stage keys start with "stages."
  KeyKind kind;
  const char* unit;      ///< SI unit of the value ("" if dimensionless)
  double min;            ///< allowed range (numbers, and every list element)
  double max;
  bool min_open;         ///< true: min itself is not allowed
  bool max_open;
  const char* choices;   ///< strings: allowed values separated by '|'
  const char* effect;    ///< "" or the effects.* flag that must be true for this key to be given
  const char* help;
};

/// All keys of the top-level tables.
std::span<const KeyDecl> SceneKeys();
/// Keys of one [[stages]] entry (path "stages.<key>").
std::span<const KeyDecl> StageKeys();

/// Alternative spellings with an explicit unit: key_mm for m, key_um_per_s / key_mm_per_s for m/s,
/// key_mpa / key_gpa for Pa. Returns the factor to SI, or 0 if `suffix` does not fit `unit`.
double UnitAliasFactor(const std::string& unit, const std::string& suffix);
/// The suffixes accepted for a unit, e.g. {"_mm"} for "m".
std::span<const char* const> UnitAliases(const std::string& unit);

}  // namespace gouge::dem
