// The limits on the size and shape of every input file gouge reads (scenes, studies and solver settings
// in TOML; parameter and result files in JSON), checked on the raw bytes before a parser sees them.
//
// Why before: toml11 3.7.1 parses arrays and inline tables by recursive descent (a document nested
// 10,000 deep overflows the stack), and it finds the start of the current line for every value, so a
// long line costs the square of its length; nlohmann::json builds nested values recursively too. A
// pre-scan that only counts brackets outside strings and comments is linear and cannot overflow, and
// the parsers then only see documents whose depth, line length and size keep them fast and on the
// stack. bench/parse_time.sh measures the parse time against the size within these limits.
//
// Every limit is far above what a real file needs (a scene is about 2 KB with lines under 100 bytes
// and depth 2); a file past one is refused with an InputError naming the limit and the line.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace gouge {

inline constexpr std::size_t kMaxTomlBytes = 256 * 1024;       ///< a scene, study or settings file
inline constexpr std::size_t kMaxTomlLineBytes = 1024;         ///< one line of a TOML file
inline constexpr std::size_t kMaxJsonBytes = 16 * 1024 * 1024;  ///< a params.json or result file
/// Brackets and braces open at once, plus the segments of a dotted key (a.b.c is 3).
inline constexpr int kMaxNestingDepth = 64;
inline constexpr std::size_t kMaxArrayLength = 10000;  ///< entries of one TOML array or inline table
inline constexpr std::size_t kMaxStudyRuns = 10000;    ///< runs of one study (sets x points x seeds)
/// [[stages]] of one scene: every key's line is looked up from the start of the text, so the cost of a
/// scene grows with stages x size (bench/parse_time.sh)
inline constexpr std::size_t kMaxSceneStages = 256;

enum class TextSyntax { kToml, kJson };

/// The bytes of the file at `path`, reading at most max_bytes + 1 of them (so /dev/zero or a fifo ends
/// too). Throws InputError naming `path` when it cannot be opened, is a folder, or is larger than
/// max_bytes; `what` says what the file should be ("a scene file (TOML)").
std::string ReadBoundedFile(const std::string& path, std::size_t max_bytes, const std::string& what);

/// Throws InputError (key "(syntax)", with the line) if `text` is larger than the syntax's size limit,
/// nests deeper than kMaxNestingDepth, has a TOML array or inline table of more than kMaxArrayLength
/// entries, or a TOML line longer than kMaxTomlLineBytes. Strings and comments are skipped as the
/// syntax defines them; anything else that is malformed is left to the parser.
void CheckTextShape(std::string_view text, const std::string& source, TextSyntax syntax);

}  // namespace gouge
