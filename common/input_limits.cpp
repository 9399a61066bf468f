#include "common/input_limits.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include "common/input_error.h"

namespace gouge {

namespace {

std::string Bytes(std::size_t n) {
  if (n >= 1024 * 1024 && n % (1024 * 1024) == 0) return std::to_string(n / (1024 * 1024)) + " MiB";
  if (n >= 1024 && n % 1024 == 0) return std::to_string(n / 1024) + " KiB";
  return std::to_string(n) + " bytes";
}

std::size_t LineOf(std::string_view text, std::size_t offset) {
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(
                                                                                    std::min(offset, text.size())),
                                                 '\n'));
}

[[noreturn]] void Refuse(std::string_view text, const std::string& source, std::size_t offset, const std::string& what) {
  throw InputError(source, "(syntax)", "line " + std::to_string(LineOf(text, offset)), what);
}

// The TOML pre-scan: a state machine over the bytes that knows strings, comments, table headers, keys
// and values only as far as needed to count what is open. Malformed text is passed on unjudged.
class TomlShape {
 public:
  TomlShape(std::string_view text, const std::string& source) : t_(text), source_(source) {}

  void Check() {
    CheckLines();
    bool line_start = true, in_key = false;
    int segments = 0;
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (line_start) {
        if (c == ' ' || c == '\t' || c == '\r' || c == '\n') { ++i_; continue; }
        line_start = false;
        if (c == '#') { SkipComment(); line_start = true; continue; }
        if (c == '[') { Header(); line_start = true; continue; }
        in_key = true;
        segments = 1;
        continue;
      }
      if (in_key) {
        if (c == '"' || c == '\'') { SkipString(); continue; }
        if (c == '.') ++segments;
        if (c == '=') {
          in_key = false;
          Depth(static_cast<int>(stack_.size()) + segments, i_);
        } else if (c == '}' && !stack_.empty() && stack_.back().kind == '{') {
          in_key = false;  // an empty inline table
          stack_.pop_back();
        } else if (c == '\n' && stack_.empty()) {
          in_key = false;
          line_start = true;
        }
        ++i_;
        continue;
      }
      // a value
      switch (c) {
        case '"':
        case '\'':
          SkipString();
          continue;
        case '#':
          SkipComment();
          continue;
        case '[':
        case '{':
          stack_.push_back({c, 0});
          Depth(static_cast<int>(stack_.size()), i_);
          if (c == '{') in_key = true, segments = 1;
          break;
        case ',':
          if (!stack_.empty()) {
            if (++stack_.back().commas >= kMaxArrayLength) {
              Refuse(t_, source_, i_,
                     std::string(stack_.back().kind == '[' ? "an array" : "an inline table") + " of more than " +
                         std::to_string(kMaxArrayLength) + " entries (the limit of gouge's input files)");
            }
            if (stack_.back().kind == '{') in_key = true, segments = 1;
          }
          break;
        case ']':
        case '}':
          if (!stack_.empty() && stack_.back().kind == (c == ']' ? '[' : '{')) stack_.pop_back();
          break;
        case '\n':
          if (stack_.empty()) line_start = true;
          break;
        default:
          break;
      }
      ++i_;
    }
  }

 private:
  struct Open {
    char kind;
    std::size_t commas;
  };
  std::string_view t_;
  const std::string& source_;
  std::size_t i_ = 0;
  std::vector<Open> stack_;

  void CheckLines() const {
    std::size_t start = 0;
    for (std::size_t k = 0; k <= t_.size(); ++k) {
      if (k == t_.size() || t_[k] == '\n') {
        if (k - start > kMaxTomlLineBytes) {
          Refuse(t_, source_, start,
                 "a line of " + std::to_string(k - start) + " bytes; allowed at most " +
                     std::to_string(kMaxTomlLineBytes) + " (split a long array over lines after its commas)");
        }
        start = k + 1;
      }
    }
  }

  void Depth(int depth, std::size_t at) const {
    if (depth > kMaxNestingDepth) {
      Refuse(t_, source_, at,
             "nested deeper than " + std::to_string(kMaxNestingDepth) +
                 " levels (arrays, inline tables and dotted-key segments; the limit of gouge's input files)");
    }
  }

  void SkipComment() {
    while (i_ < t_.size() && t_[i_] != '\n') ++i_;
  }

  // [table] or [[array.of.tables]]: the segments of its key count as depth
  void Header() {
    const std::size_t at = i_;
    int segments = 1;
    ++i_;
    while (i_ < t_.size() && t_[i_] != '\n') {
      const char c = t_[i_];
      if (c == '"' || c == '\'') { SkipString(); continue; }
      if (c == '.') ++segments;
      if (c == '#') { SkipComment(); break; }
      ++i_;
    }
    Depth(segments, at);
  }

  // A basic ("...", """...""") or literal ('...', '''...''') string from its opening quote; i_ ends
  // past the closing quote (or at the end of the line for an unclosed one-line string).
  void SkipString() {
    const char q = t_[i_];
    const bool multi = t_.substr(i_, 3) == std::string(3, q);
    i_ += multi ? 3 : 1;
    while (i_ < t_.size()) {
      const char c = t_[i_];
      if (c == '\\' && q == '"') { i_ += 2; continue; }
      if (!multi && c == '\n') return;
      if (c == q && (!multi || t_.substr(i_, 3) == std::string(3, q))) {
        i_ += multi ? 3 : 1;
        return;
      }
      ++i_;
    }
  }
};

void CheckJsonShape(std::string_view t, const std::string& source) {
  int depth = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '"') {
      for (++i; i < t.size() && t[i] != '"'; ++i) {
        if (t[i] == '\\') ++i;
      }
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNestingDepth) {
        Refuse(t, source, i,
               "nested deeper than " + std::to_string(kMaxNestingDepth) +
                   " levels of arrays and objects (the limit of gouge's JSON input)");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

std::string ReadBoundedFile(const std::string& path, std::size_t max_bytes, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "", "", what + " (this is a folder)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", what + " (it cannot be read: missing, or no permission?)");
  std::string text;
  char chunk[65536];
  while (in) {
    in.read(chunk, sizeof chunk);
    if (in.bad()) throw InputError(path, "", "", what + " (reading it failed)");
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw InputError(path, "(size)", "more than " + Bytes(max_bytes),
                       what + " of at most " + Bytes(max_bytes) + " (the limit of gouge's input files)");
    }
  }
  return text;
}

void CheckTextShape(std::string_view text, const std::string& source, TextSyntax syntax) {
  const std::size_t max_bytes = syntax == TextSyntax::kToml ? kMaxTomlBytes : kMaxJsonBytes;
  if (text.size() > max_bytes) {
    throw InputError(source, "(size)", Bytes(text.size()),
                     "at most " + Bytes(max_bytes) + " of text (the limit of gouge's input files)");
  }
  if (syntax == TextSyntax::kToml) {
    TomlShape(text, source).Check();
  } else {
    CheckJsonShape(text, source);
  }
}

}  // namespace gouge
