// The input limits of common/input_limits.h and the readers that check them first (common/toml_input,
// common/json_input): documents nested past the limit, too long, too large or unbounded are refused
// with an InputError naming the file and line, before a recursive parser sees them; a JSON object with
// a key twice is refused; parse time grows linearly with the size up to the limit.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>

#include "common/input_error.h"
#include "common/input_limits.h"
#include "common/json_input.h"
#include "common/toml_input.h"

namespace gouge {
namespace {

std::string Repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

// concatenation by append (GCC 12 warns falsely on "literal" + std::string temporaries)
std::string Cat(std::initializer_list<std::string> parts) {
  std::string out;
  for (const auto& p : parts) out += p;
  return out;
}

// the InputError's message, or "" if the call did not throw one
template <class F>
std::string Refusal(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(InputLimits, DeeplyNestedTomlIsRefusedBeforeParsing) {
  // arrays and inline tables, on one line (refused for its length) and over lines (for its depth)
  for (const std::string& text :
       {Cat({"a = ", Repeat("[", 10000), Repeat("]", 10000)}), Cat({"a = ", Repeat("{b = ", 10000), "1", Repeat("}", 10000)}),
        Cat({"a = ", Repeat("[\n", 10000), Repeat("]\n", 10000)}),
        Cat({"a = ", Repeat("{b = [\n", 5000), "1", Repeat("]}\n", 5000)}), Cat({"a", Repeat(".a", 100), " = 1"}),
        Cat({"[a", Repeat(".a", 100), "]\n"})}) {
    const std::string why = Refusal([&] { ParseTomlText(text, "n.toml"); });
    EXPECT_NE(why.find("n.toml"), std::string::npos) << text.substr(0, 40);
    EXPECT_TRUE(why.find("nested deeper than 64") != std::string::npos ||
                why.find("allowed at most 1024") != std::string::npos)
        << why;
  }
  // the depth limit itself: 64 levels parse, 65 do not
  EXPECT_NO_THROW(ParseTomlText(Cat({"a = ", Repeat("[\n", 64), Repeat("]\n", 64)}), "ok.toml"));
  EXPECT_NE(Refusal([&] { ParseTomlText(Cat({"a = ", Repeat("[\n", 65), Repeat("]\n", 65)}), "deep.toml"); })
                .find("line 65: nested deeper than 64"),
            std::string::npos);
}

TEST(InputLimits, BracketsInStringsAndCommentsDoNotCount) {
  const std::string text = Cat({"a = \"", Repeat("[", 500), "\"\nb = '", Repeat("{", 500), "'\n# ", Repeat("[", 900),
                                "\nc = \"\"\"\n", Repeat("[", 800), "\n\"\"\"\nd = [1, [2, [3]]]  # ]]]]\n"});
  const toml::value v = ParseTomlText(text, "strings.toml");
  EXPECT_EQ(toml::find<std::string>(v, "a").size(), 500u);
  EXPECT_EQ(toml::find(v, "d").as_array().size(), 2u);
}

TEST(InputLimits, LongArraysLinesAndFilesAreRefused) {
  const std::string ok = Cat({"radii = [", Repeat("0.1,\n", kMaxArrayLength - 1), "0.1]\n"});
  EXPECT_EQ(toml::find(ParseTomlText(ok, "ok.toml"), "radii").as_array().size(), kMaxArrayLength);
  EXPECT_NE(Refusal([&] { ParseTomlText(Cat({"radii = [", Repeat("0.1,\n", kMaxArrayLength), "0.1]\n"}), "long.toml"); })
                .find("an array of more than 10000 entries"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ParseTomlText(Cat({"a = [", Repeat("1, ", 400), "1]\n"}), "wide.toml"); })
                .find("line 1: a line of"),
            std::string::npos);
  EXPECT_NE(Refusal([&] { ParseTomlText(Repeat("[[stages]]\ntype = \"shear\"\n", 20000), "big.toml"); })
                .find("at most 256 KiB"),
            std::string::npos);
}

TEST(InputLimits, UnboundedFilesAreReadOnlyToTheLimit) {
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(Refusal([] { ParseTomlFile("/dev/zero"); }).find("/dev/zero"), std::string::npos);
  EXPECT_NE(Refusal([] { ParseJsonFile("/dev/zero"); }).find("at most 16 MiB"), std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
  EXPECT_NE(Refusal([] { ParseTomlFile("/"); }).find("folder"), std::string::npos);
  EXPECT_NE(Refusal([] { ParseTomlFile("/nonexistent/x.toml"); }).find("cannot be read"), std::string::npos);
}

// The parse time of the largest accepted documents: arrays broken over lines and many tables.
// toml11 finds the start of the line for every value, so the line limit bounds the cost per value.
TEST(InputLimits, ParseTimeStaysBoundedUpToTheLimits) {
  std::string rows;
  for (int line = 0; line < 200; ++line) rows += Cat({"[", Repeat("1,", 499), "1],\n"});
  const std::string text = Cat({"a = [\n", rows.substr(0, rows.size() - 2), "]\n"});
  ASSERT_LT(text.size(), kMaxTomlBytes);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(ParseTomlText(text, "wide.toml"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 30.0) << "200 lines of 500 values";
}

TEST(JsonInput, DeepNestingAndDuplicateKeysAreRefused) {
  const std::string deep = Cat({"{\"G\": ", Repeat("[", 100000), Repeat("]", 100000), "}"});
  EXPECT_NE(Refusal([&] { ParseJsonText(deep, "params.json"); }).find("nested deeper than 64"), std::string::npos);
  EXPECT_NO_THROW(ParseJsonText(Cat({"{\"G\": ", Repeat("[", 63), Repeat("]", 63), "}"}), "ok.json"));
  const std::string twice = "{\"parameters\": {\"G\": {\"value\": 1}, \"G\": {\"value\": 2}}}";
  const std::string why = Refusal([&] { ParseJsonText(twice, "params.json"); });
  EXPECT_NE(why.find("\"G\""), std::string::npos) << why;
  EXPECT_NE(why.find("given twice"), std::string::npos) << why;
  // the same key in two different objects is fine; brackets inside strings do not count
  EXPECT_NO_THROW(ParseJsonText(Cat({"{\"a\": {\"v\": 1}, \"b\": {\"v\": 2}, \"s\": \"", Repeat("[", 100), "\"}"}), "x"));
  EXPECT_NE(Refusal([&] { ParseJsonText("{\"a\": 1,", "cut.json"); }).find("valid JSON"), std::string::npos);
}

}  // namespace
}  // namespace gouge
