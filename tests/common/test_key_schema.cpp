// The key declarations (common/key_schema.h) and their TOML and JSON readers: an unknown key, a wrong
// type, a value out of range or not in the set, a missing required key, each one InputError naming the
// file, the key, the value and what is allowed; absent keys take their declared default.
#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "common/input_error.h"
#include "common/json_keys.h"
#include "common/key_schema.h"
#include "common/toml_input.h"
#include "common/toml_keys.h"

namespace gouge {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using K = KeyKind;

constexpr KeyDecl kKeys[] = {
    {"box.width", K::kDouble, "m", 0, kInf, true, true, "", kRequired, "", "a length"},
    {"box.fill", K::kDouble, "", 0, 1, true, false, "", "0.5", "", "a fraction in (0, 1]"},
    {"run.count", K::kInteger, "", 1, 100, false, false, "", "10", "", "how many"},
    {"run.mode", K::kString, "", 0, 0, false, false, "fast|exact", "exact", "", "a choice"},
    {"run.verbose", K::kBool, "", 0, 0, false, false, "", "false", "", "a switch"},
    {"run.radii", K::kDoubleList, "m", 0, 1, true, false, "", "0.1, 0.2", "", "a list"},
    {"run.speed", K::kDouble, "m/s", 0, 10, false, false, "", "", "", "derived by the reader"},
};

KeyValues Read(const std::string& text) {
  KeyValues values(kKeys);
  ReadTomlKeys(ParseTomlText(text, "t.toml"), "", "t.toml", values);
  return values;
}

// The InputError that reading `text` throws (a failed expectation if it throws none).
InputError ErrorOf(const std::string& text) {
  try {
    Read(text);
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line: " << e.what();
    return e;
  }
  ADD_FAILURE() << "accepted: " << text;
  return InputError("", "", "", "");
}

TEST(KeySchema, ReadsDeclaredKeysInSiUnits) {
  const KeyValues v = Read("[box]\nwidth_mm = 2.5\nfill = 1\n[run]\ncount = 7\nmode = \"fast\"\nradii = [0.5, 1]\n");
  EXPECT_DOUBLE_EQ(v.Number("box.width"), 2.5e-3);
  EXPECT_DOUBLE_EQ(v.Number("box.fill"), 1.0);  // the closed upper end is allowed
  EXPECT_EQ(v.Integer("run.count"), 7);
  EXPECT_EQ(v.Text("run.mode"), "fast");
  ASSERT_EQ(v.At("run.radii").list.size(), 2u);
  EXPECT_DOUBLE_EQ(v.At("run.radii").list[1], 1.0);
  EXPECT_EQ(v.At("box.width").where, "t.toml:2");
  EXPECT_EQ(v.At("box.width").written, "2.5");
}

TEST(KeySchema, UnknownKeyNamesTheKeyASuggestionAndTheTablesKeys) {
  const InputError e = ErrorOf("[box]\nwidht = 1.0\n");
  EXPECT_EQ(e.source(), "t.toml:2");
  EXPECT_EQ(e.key(), "box.widht");
  EXPECT_EQ(e.value(), "1.0");
  EXPECT_NE(e.allowed().find("unknown key; did you mean 'box.width'?"), std::string::npos) << e.what();
  EXPECT_NE(e.allowed().find("Keys of [box]: width, fill"), std::string::npos) << e.what();
  const InputError t = ErrorOf("[bux]\nzzz = 1\n");
  EXPECT_EQ(t.key(), "bux.zzz");
  EXPECT_NE(t.allowed().find("Tables: [box], [run]"), std::string::npos) << t.what();
}

TEST(KeySchema, WrongTypeIsRefusedWithWhatIsAllowed) {
  const InputError s = ErrorOf("[box]\nwidth = \"wide\"\n");
  EXPECT_EQ(s.key(), "box.width");
  EXPECT_EQ(s.allowed(), "wrong type: allowed: a number in (0, inf) m");
  EXPECT_EQ(ErrorOf("[run]\ncount = 2.5\n").allowed(), "wrong type: allowed: an integer in [1, 100]");
  EXPECT_EQ(ErrorOf("[run]\nverbose = 1\n").allowed(), "wrong type: allowed: true or false");
  EXPECT_EQ(ErrorOf("[run]\nradii = 0.5\n").key(), "run.radii");
  EXPECT_EQ(ErrorOf("[run]\nradii = [0.5, \"x\"]\n").key(), "run.radii");
  // a whole float is an integer
  EXPECT_EQ(Read("[run]\ncount = 3.0\n").Integer("run.count"), 3);
}

TEST(KeySchema, RangeEndsOpenAndClosed) {
  EXPECT_EQ(ErrorOf("[box]\nwidth = 0.0\n").allowed(), "allowed: a number in (0, inf) m");
  EXPECT_EQ(ErrorOf("[box]\nfill = 1.5\n").value(), "1.5");
  EXPECT_EQ(ErrorOf("[box]\nfill = 0\n").allowed(), "allowed: a number in (0, 1]");
  EXPECT_EQ(ErrorOf("[run]\ncount = 0\n").allowed(), "allowed: an integer in [1, 100]");
  EXPECT_EQ(ErrorOf("[run]\nradii = [0.5, 2.0]\n").allowed(), "allowed: a list of numbers, each in (0, 1] m");
  EXPECT_EQ(ErrorOf("[box]\nwidth = nan\n").allowed(), "not a finite number: allowed: a number in (0, inf) m");
  EXPECT_NE(ErrorOf("[box]\nfill_mm = 1\n").key(), "");  // no alias for a dimensionless key: unknown
  // through a unit alias the range applies to the SI value
  EXPECT_NE(ErrorOf("[run]\nspeed_mm_per_s = 20000\n").allowed().find("(after unit conversion)"), std::string::npos);
}

TEST(KeySchema, ChoicesAreASet) {
  const InputError e = ErrorOf("[run]\nmode = \"slow\"\n");
  EXPECT_EQ(e.key(), "run.mode");
  EXPECT_EQ(e.value(), "\"slow\"");
  EXPECT_EQ(e.allowed(), "allowed: one of {fast,exact}");
  EXPECT_EQ(Read("[run]\nmode = \"exact\"\n").Text("run.mode"), "exact");
}

TEST(KeySchema, AbsentKeysTakeTheirDeclaredDefault) {
  const KeyValues v = Read("[box]\nwidth = 1.0\n");
  EXPECT_FALSE(v.Has("box.fill"));
  EXPECT_DOUBLE_EQ(v.Number("box.fill"), 0.5);
  EXPECT_EQ(v.Integer("run.count"), 10);
  EXPECT_EQ(v.Text("run.mode"), "exact");
  EXPECT_FALSE(v.Bool("run.verbose"));
  EXPECT_EQ(DefaultValue(DeclOf(kKeys, "run.radii")).list, (std::vector<double>{0.1, 0.2}));
  // a derived default is the reader's; a required key has none
  EXPECT_DOUBLE_EQ(v.NumberOr("run.speed", 3.0), 3.0);
  EXPECT_THROW(v.Number("run.speed"), std::logic_error);
  EXPECT_THROW(DefaultValue(DeclOf(kKeys, "box.width")), std::logic_error);
  EXPECT_THROW(DeclOf(kKeys, "run.colour"), std::logic_error);
}

TEST(KeySchema, ADefaultOutsideItsOwnRangeIsABugInTheTable) {
  constexpr KeyDecl bad = {"x.y", K::kDouble, "", 0, 1, false, false, "", "2", "", "default out of range"};
  EXPECT_THROW(DefaultValue(bad), std::logic_error);
  constexpr KeyDecl bad_choice = {"x.z", K::kString, "", 0, 0, false, false, "a|b", "c", "", "default not in the set"};
  EXPECT_THROW(DefaultValue(bad_choice), std::logic_error);
}

TEST(KeySchema, RequiredKeysAndKeysGivenTwice) {
  KeyValues v = Read("[box]\nfill = 0.3\n");
  try {
    v.CheckRequired("t.toml");
    FAIL() << "no error for the missing box.width";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "t.toml");
    EXPECT_EQ(e.key(), "box.width");
    EXPECT_EQ(e.value(), "(missing)");
    EXPECT_EQ(e.allowed(), "required; allowed: a number in (0, inf) m");
  }
  const InputError twice = ErrorOf("[box]\nwidth = 0.001\nwidth_mm = 1.0\n");
  EXPECT_NE(twice.allowed().find("given twice"), std::string::npos) << twice.what();
}

TEST(KeySchema, NumbersFromElsewhereAreCheckedAgainstTheSameRange) {
  const KeyDecl& fill = DeclOf(kKeys, "box.fill");
  EXPECT_NO_THROW(CheckNumber(fill, 0.25, "command line"));
  try {
    CheckNumber(fill, 1.25, "command line", "--fill");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "command line");
    EXPECT_EQ(e.key(), "--fill");
    EXPECT_EQ(e.value(), "1.25");
    EXPECT_EQ(e.allowed(), "allowed: a number in (0, 1]");
  }
  EXPECT_THROW(CheckNumber(DeclOf(kKeys, "run.count"), 2.5, "here"), InputError);
  EXPECT_THROW(CheckNumber(fill, std::numeric_limits<double>::quiet_NaN(), "here"), InputError);
}

TEST(KeySchema, JsonValuesAreCheckedTheSameWay) {
  const KeyDecl& count = DeclOf(kKeys, "run.count");
  EXPECT_EQ(CheckValue(count, RawFromJson(nlohmann::json(42)), 1.0, "p.json", "count").integer, 42);
  try {
    CheckValue(count, RawFromJson(nlohmann::json::parse("-1.0")), 1.0, "p.json", "count");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.value(), "-1");  // the shortest form of the number, not JSON's text
    EXPECT_EQ(e.allowed(), "allowed: an integer in [1, 100]");
  }
  EXPECT_THROW(CheckValue(count, RawFromJson(nlohmann::json("7")), 1.0, "p.json", "count"), InputError);
  EXPECT_THROW(CheckValue(count, RawFromJson(nlohmann::json(nullptr)), 1.0, "p.json", "count"), InputError);
  const KeyDecl& mode = DeclOf(kKeys, "run.mode");
  EXPECT_EQ(CheckValue(mode, RawFromJson(nlohmann::json("fast")), 1.0, "p.json", "mode").text, "fast");
}

TEST(KeySchema, TablesAndSuggestions) {
  EXPECT_EQ(TablesOf(kKeys), "[box], [run]");
  EXPECT_EQ(SuggestKey(kKeys, "run.mdoe"), "run.mode");
  EXPECT_EQ(SuggestKey(kKeys, "box.width_nm"), "box.width_mm");
  EXPECT_EQ(SuggestKey(kKeys, "completely.else"), "");
  double factor = 0.0;
  EXPECT_EQ(FindKey(kKeys, "run.speed_um_per_s", &factor), &DeclOf(kKeys, "run.speed"));
  EXPECT_DOUBLE_EQ(factor, 1e-6);
  EXPECT_EQ(FindKey(kKeys, "run.speed_um_per_s", &factor, /*use_aliases=*/false), nullptr);
  EXPECT_EQ(NumberText(9.0e15), "9e+15");
  EXPECT_EQ(NumberText(-kInf), "-inf");
}

}  // namespace
}  // namespace gouge
