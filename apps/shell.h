// Small helpers for sub-commands that start other programs (gouge itself, python plots) through a shell.
#pragma once

#include <string>

namespace gouge::apps {

/// s in single quotes for /bin/sh, with embedded single quotes escaped.
std::string Quote(const std::string& s);

/// Path of the running gouge binary (/proc/self/exe), or "gouge" (found on PATH) if it cannot be read.
std::string SelfPath();

}  // namespace gouge::apps
