// params.json: the homogenized parameter record that cosserat/ reads (docs/reference/params-json.md). Every
// entry carries value, standard error, unit, strain window and provenance; the reader validates
// against the one table of keys below and throws gouge::InputError naming file, key and range.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <limits>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "common/key_schema.h"

namespace gouge::homogenize {

/// Where a number came from.
struct Provenance {
  std::vector<std::string> runs;  ///< run folders
  int stage = -1;                 ///< stage index in the scene (-1: not stage-specific)
  double strain_begin = std::numeric_limits<double>::quiet_NaN();  ///< window used
  double strain_end = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> seeds;         ///< seeds of the ensemble (one entry for a single run)
  std::string method;             ///< one line: how it was computed
};

/// One exported parameter.
struct Parameter {
  double value = std::numeric_limits<double>::quiet_NaN();
  double standard_error = std::numeric_limits<double>::quiet_NaN();  ///< NaN: not estimated
  std::string unit;
  Provenance provenance;
};

/// The table of keys (common/key_schema.h declarations, unit "" = dimensionless; the format is
/// docs/reference/params-json.md), in output order.
std::span<const KeyDecl> ParameterTable();
/// The unit a params.json entry of `d` carries ("1" for a dimensionless one).
std::string UnitOf(const KeyDecl& d);

/// Schema tag written to and required in every params.json.
inline constexpr const char* kParamsSchema = "gouge.params/1";

/// The record.
class ParameterSet {
 public:
  /// Sets key (must be in the table; the unit comes from it). Throws InputError for an unknown key.
  void Set(const std::string& key, double value, double standard_error, const Provenance& provenance);
  bool Has(const std::string& key) const { return entries_.count(key) > 0; }
  /// Throws InputError if absent.
  const Parameter& Get(const std::string& key) const;
  const std::map<std::string, Parameter>& entries() const { return entries_; }
  /// Free-form description of the source (scene, code version), written as "source".
  nlohmann::json& source() { return source_; }
  const nlohmann::json& source() const { return source_; }

 private:
  std::map<std::string, Parameter> entries_;
  nlohmann::json source_ = nlohmann::json::object();
};

/// JSON form: {"schema": ..., "source": {...}, "parameters": {key: {value, standard_error, unit,
/// window: {stage, strain_begin, strain_end}, provenance: {runs, seeds, method}}}}. NaN -> null.
nlohmann::json ToJson(const ParameterSet& p);
/// Validates and parses; `source` names the file in errors.
ParameterSet FromJson(const nlohmann::json& j, const std::string& source);

/// Writes params.json atomically (temporary name, then rename: a reader never sees half a file).
void WriteParams(const std::string& path, const ParameterSet& p);
/// Reads and validates params.json: schema tag, known keys only, value and unit present, unit as in
/// the table, value finite and within range, standard_error >= 0 or null, required keys present.
ParameterSet ReadParams(const std::string& path);

/// Invariant coefficients g from h by duality (docs/theory/cosserat.md#plasticity): g1,2 = [(h1+h2)^-1 +- (h1-h2)^-1] / 2.
std::array<double, 4> DualCoefficients(const std::array<double, 4>& h);

}  // namespace gouge::homogenize
