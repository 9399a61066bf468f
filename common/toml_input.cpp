#include "common/toml_input.h"

#include <sstream>

#include "common/input_error.h"
#include "common/input_limits.h"

namespace gouge {

std::optional<Utf8Fault> FirstInvalidUtf8(std::string_view text) {
  Utf8Fault at;
  std::size_t i = 0;
  const std::size_t n = text.size();
  auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  while (i < n) {
    const unsigned char b = byte(i);
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte (RFC 3629 table)
    if (b < 0x80) len = 1;
    else if (b >= 0xC2 && b <= 0xDF) len = 2;
    else if (b == 0xE0) len = 3, lo = 0xA0;
    else if (b >= 0xE1 && b <= 0xEC) len = 3;
    else if (b == 0xED) len = 3, hi = 0x9F;  // no UTF-16 surrogates
    else if (b >= 0xEE && b <= 0xEF) len = 3;
    else if (b == 0xF0) len = 4, lo = 0x90;
    else if (b >= 0xF1 && b <= 0xF3) len = 4;
    else if (b == 0xF4) len = 4, hi = 0x8F;  // nothing past U+10FFFF
    bool ok = len != 0 && i + len <= n;
    for (std::size_t k = 1; ok && k < len; ++k) {
      const unsigned c = byte(i + k);
      ok = k == 1 ? (c >= lo && c <= hi) : (c >= 0x80 && c <= 0xBF);
    }
    if (!ok) {
      at.offset = i;
      return at;
    }
    if (b == '\n') {
      ++at.line;
      at.column = 1;
    } else {
      ++at.column;
    }
    i += len;
  }
  return std::nullopt;
}

toml::value ParseTomlText(const std::string& text, const std::string& source) {
  if (const auto bad = FirstInvalidUtf8(text)) {
    throw InputError(source, "(syntax)", "byte " + std::to_string(bad->offset + 1),
                     "not valid TOML: line " + std::to_string(bad->line) + ", column " +
                         std::to_string(bad->column) + " is not UTF-8 (TOML files must be UTF-8 text)");
  }
  CheckTextShape(text, source, TextSyntax::kToml);
  try {
    std::istringstream in(text);
    return toml::parse(in, source);
  } catch (const std::exception& e) {
    std::string msg = e.what();
    for (char& c : msg) c = c == '\n' ? ' ' : c;
    throw InputError(source, "(syntax)", "", "not valid TOML: " + msg);
  }
}

toml::value ParseTomlFile(const std::string& path) {
  return ParseTomlText(ReadBoundedFile(path, kMaxTomlBytes, "a readable TOML file"), path);
}

}  // namespace gouge
