// Every scene key, declared once with its type, SI unit, range, default, the effect it belongs to and
// help text (the declaration format and its checks are common/key_schema.h, in the manner of deal.II's
// declare_entry). The parser (scene.cpp) rejects anything else; `gouge keys` lists these tables.
#pragma once

#include <span>

#include "common/key_schema.h"

namespace gouge::dem {

/// All keys of the top-level tables. KeyDecl::needs is "" or the effects.* flag that must be true for
/// the key to be given.
std::span<const KeyDecl> SceneKeys();
/// Keys of one [[stages]] entry (path "stages.<key>"). KeyDecl::needs is "" or the stage type
/// (compress, shear) the key belongs to.
std::span<const KeyDecl> StageKeys();

}  // namespace gouge::dem
