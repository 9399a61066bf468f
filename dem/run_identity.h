// A run's identity: 64 random bits drawn when the run starts, written in hex to the run folder's run.id
// and carried by every file the run writes (restart files, run.h5, each snapshot) with the hash of
// its resolved scene, so that a file copied in from another run folder is refused by what reads it.
#pragma once

#include <cstdint>
#include <string>

namespace gouge::dem {

inline constexpr const char* kRunIdFile = "run.id";

/// A new run identity, never 0 (0 stands for "not recorded").
std::uint64_t NewRunId();
/// 16 hex digits, as run.id holds it.
std::string RunIdText(std::uint64_t id);
/// A 64-bit FNV-1a hash of a text (the resolved scene; a section of a restart file).
std::uint64_t HashText(const std::string& text);

/// The identity in run_dir/run.id, or 0 if the file is missing or does not hold one.
std::uint64_t ReadRunIdFile(const std::string& run_dir);

}  // namespace gouge::dem
