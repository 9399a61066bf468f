// Scene overrides: a base scene's TOML with dotted-key values replaced, as a study varies them.
//
// Addressing (every key of `gouge keys`, with or without its unit suffix):
//   "material.rolling_friction" = 0.25      a key of a top-level table
//   "box.lx_mm" = 8.0                        a unit-suffixed spelling replaces every spelling of the key
//   "stages.1.velocity_um_per_s" = 300.0     key of the [[stages]] entry with 0-based index 1
// A zero for a key whose effect cannot take zero (material.friction, material.rolling_friction,
// material.rolling_damping, material.restitution) switches that effect OFF: effects.<effect> = false and
// every key of the effect is removed (the scene parser rejects them otherwise). Switching
// rolling_resistance off also switches rolling_damping off (the dashpot belongs to the rolling spring).
// A nonzero value of such a key switches its effect on. "output.vtk" = false removes output.vtk_strain.
#pragma once

#include <toml.hpp>

#include <string>
#include <utility>
#include <vector>

namespace gouge::study {

/// One override: dotted key (see above) and its TOML value.
using Override = std::pair<std::string, toml::value>;

/// The base scene text with the overrides applied (in order), validated by dem::ParseSceneText.
/// Throws gouge::InputError naming override_source (default base_source) and the key for an unknown
/// key or bad stage index, and the scene parser's error (file, key, value, range) for a bad value.
std::string ApplyOverrides(const std::string& base_text, const std::string& base_source,
                           const std::vector<Override>& overrides, const std::string& override_source = "");

/// Checks that `key` addresses a scene key (without a base scene: stage indices are not checked).
/// Throws InputError(source, key, ...) otherwise.
void CheckOverrideKey(const std::string& key, const std::string& source);

/// A value as it reads in a run id or a table cell: 0.5, 1e+07, true, "flat", [0.2, 0.1].
std::string ValueText(const toml::value& v);

}  // namespace gouge::study
