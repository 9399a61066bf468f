#include "dem/plates.h"

namespace gouge::dem {

PlateSurface::PlateSurface(Roughness roughness, double lx, double tooth_width, double tooth_height,
                           bool facing_up)
    : flat_(roughness == Roughness::kFlat),
      width_(flat_ ? lx : tooth_width),
      height_(flat_ ? 0.0 : tooth_height),
      half_(0.5 * width_),
      sign_(facing_up ? 1.0 : -1.0),
      teeth_(flat_ ? 0 : static_cast<int>(std::lround(lx / tooth_width))),
      facet_len_(std::sqrt(half_ * half_ + height_ * height_)) {}

}  // namespace gouge::dem
