// The shared TOML reader (common/toml_input.h): UTF-8 is checked before toml11 sees the text, and every
// failure is a InputError naming the file.
#include <gtest/gtest.h>

#include <string>

#include "common/input_error.h"
#include "common/toml_input.h"

namespace {

using gouge::FirstInvalidUtf8;

TEST(Utf8Check, AcceptsAsciiAndEveryEncodedLength) {
  EXPECT_FALSE(FirstInvalidUtf8("plain = 1\n"));
  EXPECT_FALSE(FirstInvalidUtf8("name = \"\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80\""));  // e-acute, euro, emoji
  EXPECT_FALSE(FirstInvalidUtf8("\xED\x9F\xBF \xEE\x80\x80 \xF4\x8F\xBF\xBF"));  // U+D7FF, U+E000, U+10FFFF
  EXPECT_FALSE(FirstInvalidUtf8(""));
}

TEST(Utf8Check, FindsTheFirstBadByteWithLineAndColumn) {
  const auto bad = FirstInvalidUtf8("a = 1\nb = '\xC3\xA9x\xFF'\n");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->offset, 14u);
  EXPECT_EQ(bad->line, 2u);
  EXPECT_EQ(bad->column, 8u);  // columns count characters: the two-byte e-acute is one
}

TEST(Utf8Check, RefusesWhatRfc3629Forbids) {
  for (const std::string s : {"\x80", "\xC0\xAF", "\xC1\xBF", "\xE0\x80\xAF", "\xED\xA0\x80", "\xF0\x80\x80\xAF",
                              "\xF4\x90\x80\x80", "\xF5\x80\x80\x80", "\xFF", "\xC3", "\xE2\x82", "\xE2\x28\xA1"}) {
    EXPECT_TRUE(FirstInvalidUtf8(s)) << "accepted " << ::testing::PrintToString(s);
  }
}

TEST(TomlInput, InvalidUtf8AndInvalidTomlAreSceneErrorsNamingTheFile) {
  try {
    gouge::ParseTomlText("[box]\nname = 'ab\xFF'\n", "layer.toml");
    FAIL() << "no error";
  } catch (const gouge::InputError& e) {
    EXPECT_EQ(e.source(), "layer.toml");
    EXPECT_EQ(e.key(), "(syntax)");
    EXPECT_NE(e.allowed().find("line 2, column 11"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gouge::ParseTomlText("[box", "layer.toml"), gouge::InputError);
  EXPECT_THROW(gouge::ParseTomlFile("/nonexistent/layer.toml"), gouge::InputError);
  EXPECT_EQ(gouge::ParseTomlText("[box]\nlx = 0.01\n", "layer.toml").at("box").at("lx").as_floating(), 0.01);
}

}  // namespace
