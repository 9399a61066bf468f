// The one list of supported contact-law combinations: scene effects -> instantiated kernel, chosen
// once at setup, so the hot loop has no per-contact dispatch. The rows' order does not matter; a combination that is not
// listed is a scene error that prints the list.
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "dem/contact/effective.h"
#include "dem/force_kernel_impl.h"
#include "common/input_error.h"

namespace gouge::dem {

namespace {

enum class RollingKind { kNone, kSpring, kSpringDashpot, kSpringStableDashpot, kSpringImplicitDashpot };

using Key = std::tuple<bool /*damping*/, bool /*tangential*/, RollingKind, bool /*stable rotation*/>;
using Maker = std::function<std::unique_ptr<ForceKernel>(const Scene&, const PlateSurface&, const PlateSurface&)>;

template <class Damping, class Tangential, class Rolling, bool kStableRotation = false>
std::unique_ptr<ForceKernel> Make(const Scene& s, const PlateSurface& bottom, const PlateSurface& top,
                                  const char* name) {
  const double y_star = EffectiveYoungs(s.material.youngs_modulus, s.material.poisson_ratio);
  const double g_star = EffectiveShear(s.material.youngs_modulus, s.material.poisson_ratio);
  Damping damping{};
  if constexpr (Damping::kActive) damping = RestitutionDamping::FromRestitution(s.material.restitution, y_star, g_star);
  Tangential tangential{};
  if constexpr (Tangential::kActive) tangential = MindlinTangential{g_star, s.material.friction};
  Rolling rolling{};
  if constexpr (Rolling::kActive) rolling = Rolling{s.material.rolling_friction, s.material.rolling_damping};
  using Law = ContactLaw<HertzNormal, Damping, Tangential, Rolling>;
  return std::make_unique<ForceKernelImpl<Law, kStableRotation>>(Law(HertzNormal{y_star}, damping, tangential, rolling),
                                                                  s.dt, bottom, top, name,
                                                                  s.translation_scheme == TranslationScheme::kStable);
}

#define GOUGE_KERNEL(D, T, R, DAMP, TANG, ROLL, NAME)                                          \
  {Key{D, T, R, false}, [](const Scene& s, const PlateSurface& b, const PlateSurface& t) {    \
     return Make<DAMP, TANG, ROLL>(s, b, t, NAME);                                             \
   }}
// the same law with the stable rotation update (time.rotation = "stable"; laws with the tangential spring)
#define GOUGE_KERNEL_STABLE_ROTATION(D, R, DAMP, ROLL, NAME)                                  \
  {Key{D, true, R, true}, [](const Scene& s, const PlateSurface& b, const PlateSurface& t) {  \
     return Make<DAMP, MindlinTangential, ROLL, true>(s, b, t, NAME "+stable-rotation");       \
   }}

const std::map<Key, Maker>& Registry() {
  using RK = RollingKind;
  using StableEpsd = EpsdRolling<true, DashpotUpdate::kStable>;
  using ImplicitEpsd = EpsdRolling<true, DashpotUpdate::kImplicit>;
  static const std::map<Key, Maker> registry = {
      GOUGE_KERNEL(false, false, RK::kNone, NoDamping, NoTangential, NoRolling, "hertz"),
      GOUGE_KERNEL(false, true, RK::kNone, NoDamping, MindlinTangential, NoRolling, "hertz+mindlin"),
      GOUGE_KERNEL(false, true, RK::kSpring, NoDamping, MindlinTangential, EpsdRolling<false>,
                   "hertz+mindlin+epsd-spring"),
      GOUGE_KERNEL(false, true, RK::kSpringDashpot, NoDamping, MindlinTangential, EpsdRolling<true>,
                   "hertz+mindlin+epsd-spring-dashpot"),
      GOUGE_KERNEL(false, true, RK::kSpringStableDashpot, NoDamping, MindlinTangential, StableEpsd,
                   "hertz+mindlin+epsd-spring-stable-dashpot"),
      GOUGE_KERNEL(false, true, RK::kSpringImplicitDashpot, NoDamping, MindlinTangential, ImplicitEpsd,
                   "hertz+mindlin+epsd-spring-implicit-dashpot"),
      GOUGE_KERNEL(false, false, RK::kSpring, NoDamping, NoTangential, EpsdRolling<false>, "hertz+epsd-spring"),
      GOUGE_KERNEL(false, false, RK::kSpringDashpot, NoDamping, NoTangential, EpsdRolling<true>,
                   "hertz+epsd-spring-dashpot"),
      GOUGE_KERNEL(false, false, RK::kSpringStableDashpot, NoDamping, NoTangential, StableEpsd,
                   "hertz+epsd-spring-stable-dashpot"),
      GOUGE_KERNEL(false, false, RK::kSpringImplicitDashpot, NoDamping, NoTangential, ImplicitEpsd,
                   "hertz+epsd-spring-implicit-dashpot"),
      GOUGE_KERNEL(true, false, RK::kNone, RestitutionDamping, NoTangential, NoRolling, "hertz+damping"),
      GOUGE_KERNEL(true, true, RK::kNone, RestitutionDamping, MindlinTangential, NoRolling,
                   "hertz+damping+mindlin"),
      GOUGE_KERNEL(true, true, RK::kSpring, RestitutionDamping, MindlinTangential, EpsdRolling<false>,
                   "hertz+damping+mindlin+epsd-spring"),
      GOUGE_KERNEL(true, true, RK::kSpringDashpot, RestitutionDamping, MindlinTangential, EpsdRolling<true>,
                   "hertz+damping+mindlin+epsd-spring-dashpot"),
      GOUGE_KERNEL(true, true, RK::kSpringStableDashpot, RestitutionDamping, MindlinTangential, StableEpsd,
                   "hertz+damping+mindlin+epsd-spring-stable-dashpot"),
      GOUGE_KERNEL(true, true, RK::kSpringImplicitDashpot, RestitutionDamping, MindlinTangential, ImplicitEpsd,
                   "hertz+damping+mindlin+epsd-spring-implicit-dashpot"),
      GOUGE_KERNEL_STABLE_ROTATION(false, RK::kNone, NoDamping, NoRolling, "hertz+mindlin"),
      GOUGE_KERNEL_STABLE_ROTATION(false, RK::kSpring, NoDamping, EpsdRolling<false>, "hertz+mindlin+epsd-spring"),
      GOUGE_KERNEL_STABLE_ROTATION(false, RK::kSpringDashpot, NoDamping, EpsdRolling<true>,
                                   "hertz+mindlin+epsd-spring-dashpot"),
      GOUGE_KERNEL_STABLE_ROTATION(false, RK::kSpringStableDashpot, NoDamping, StableEpsd,
                                   "hertz+mindlin+epsd-spring-stable-dashpot"),
      GOUGE_KERNEL_STABLE_ROTATION(true, RK::kNone, RestitutionDamping, NoRolling, "hertz+damping+mindlin"),
      GOUGE_KERNEL_STABLE_ROTATION(true, RK::kSpring, RestitutionDamping, EpsdRolling<false>,
                                   "hertz+damping+mindlin+epsd-spring"),
      GOUGE_KERNEL_STABLE_ROTATION(true, RK::kSpringDashpot, RestitutionDamping, EpsdRolling<true>,
                                   "hertz+damping+mindlin+epsd-spring-dashpot"),
      GOUGE_KERNEL_STABLE_ROTATION(true, RK::kSpringStableDashpot, RestitutionDamping, StableEpsd,
                                   "hertz+damping+mindlin+epsd-spring-stable-dashpot"),
      GOUGE_KERNEL_STABLE_ROTATION(false, RK::kSpringImplicitDashpot, NoDamping, ImplicitEpsd,
                                   "hertz+mindlin+epsd-spring-implicit-dashpot"),
      GOUGE_KERNEL_STABLE_ROTATION(true, RK::kSpringImplicitDashpot, RestitutionDamping, ImplicitEpsd,
                                   "hertz+damping+mindlin+epsd-spring-implicit-dashpot"),
  };
  return registry;
}
#undef GOUGE_KERNEL
#undef GOUGE_KERNEL_STABLE_ROTATION

}  // namespace

std::string RegisteredKernels() {
  std::ostringstream o;
  for (const auto& [key, maker] : Registry()) {
    const auto& [damping, tangential, rolling, stable_rotation] = key;
    o << "  normal_damping=" << (damping ? "true " : "false") << " tangential_friction="
      << (tangential ? "true " : "false") << " rolling_resistance="
      << (rolling != RollingKind::kNone ? "true " : "false") << " rolling_damping="
      << (rolling == RollingKind::kSpringDashpot || rolling == RollingKind::kSpringStableDashpot ||
                  rolling == RollingKind::kSpringImplicitDashpot
              ? "true"
              : "false")
      << (rolling == RollingKind::kSpringStableDashpot     ? " time.rolling_dashpot=\"stable\""
          : rolling == RollingKind::kSpringImplicitDashpot ? " time.rolling_dashpot=\"implicit\""
                                                           : "")
      << (stable_rotation ? " time.rotation=\"stable\"" : "") << "\n";
  }
  return o.str();
}

std::unique_ptr<ForceKernel> MakeForceKernel(const Scene& s, const PlateSurface& bottom, const PlateSurface& top) {
  const RollingKind rolling = !s.effects.rolling_resistance ? RollingKind::kNone
                              : !s.effects.rolling_damping  ? RollingKind::kSpring
                              : s.rolling_dashpot_scheme == RollingDashpotScheme::kStable
                                  ? RollingKind::kSpringStableDashpot
                              : s.rolling_dashpot_scheme == RollingDashpotScheme::kImplicit
                                  ? RollingKind::kSpringImplicitDashpot
                                  : RollingKind::kSpringDashpot;
  const Key key{s.effects.normal_damping, s.effects.tangential_friction, rolling,
                s.rotation_scheme == RotationScheme::kStable};
  const auto it = Registry().find(key);
  if (it == Registry().end()) {
    throw InputError(s.source, "effects", "(this combination)",
                     "not a supported combination of effects; supported:\n" + RegisteredKernels());
  }
  return it->second(s, bottom, top);
}

std::unique_ptr<ForceKernel> MakeForcedRollingKernel(const Scene& s, const PlateSurface& bottom,
                                                     const PlateSurface& top) {
  // the registry's makers, bypassing the scene's effects (mu_r = 0 allowed: the equivalence test)
  if (s.rotation_scheme == RotationScheme::kStable) {
    throw std::logic_error("MakeForcedRollingKernel: only for the explicit rotation update");
  }
  const bool damping = s.effects.normal_damping;
  if (s.effects.rolling_damping) {
    return damping ? Make<RestitutionDamping, MindlinTangential, EpsdRolling<true>>(
                         s, bottom, top, "hertz+damping+mindlin+epsd-spring-dashpot (forced)")
                   : Make<NoDamping, MindlinTangential, EpsdRolling<true>>(s, bottom, top,
                                                                           "hertz+mindlin+epsd-spring-dashpot (forced)");
  }
  return damping ? Make<RestitutionDamping, MindlinTangential, EpsdRolling<false>>(
                       s, bottom, top, "hertz+damping+mindlin+epsd-spring (forced)")
                 : Make<NoDamping, MindlinTangential, EpsdRolling<false>>(s, bottom, top,
                                                                          "hertz+mindlin+epsd-spring (forced)");
}

}  // namespace gouge::dem
