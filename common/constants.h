// Numbers that dem/, homogenize/, cosserat/ and the commands share, each defined once here.
#pragma once

namespace gouge {

/// Solid fraction assumed for a packed, sheared granular layer in estimates made before a run: the
/// layer height from the grains' volume (step counts, plate inertial numbers) and the mean contact
/// force behind the time-step bounds. A measured layer has its own (homogenize's profiles).
inline constexpr double kPackedSolidFraction = 0.6;

}  // namespace gouge
