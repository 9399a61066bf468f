// Reading a TOML document for every input file of gouge (scene, study, solver settings), so that each
// refuses a bad file the same way: one InputError naming the file, "(syntax)" and what is wrong.
//
// The text is checked to be UTF-8 before toml11 sees it. TOML requires UTF-8, and toml11 3.7.1 (Debian 12)
// reads past its buffer when a literal string ('...') holds an invalid byte sequence: its error path
// rewinds one buffer with an iterator of another (found by tests/fuzz). Checking first also
// gives the user the line and column of the bad byte instead of a parser message.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <toml.hpp>

namespace gouge {

/// Where the first byte that does not belong to a valid UTF-8 sequence is (1-based line and column, in
/// bytes), or nothing when the text is valid UTF-8. Overlong forms, surrogates and code points past
/// U+10FFFF are invalid, as in RFC 3629.
struct Utf8Fault {
  std::size_t offset = 0, line = 1, column = 1;
};
std::optional<Utf8Fault> FirstInvalidUtf8(std::string_view text);

/// Parses `text` (read from `source`, a file name or "command line") as TOML. Throws InputError with
/// key "(syntax)" for invalid UTF-8, invalid TOML or text past the limits of common/input_limits.h
/// (checked first: size, nesting depth, array length, line length); never anything else.
toml::value ParseTomlText(const std::string& text, const std::string& source);

/// Reads the file at `path` (at most kMaxTomlBytes) and parses it as ParseTomlText does; an unreadable
/// or larger file is an InputError too.
toml::value ParseTomlFile(const std::string& path);

}  // namespace gouge
