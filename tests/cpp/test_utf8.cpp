#include <string>

#include <gtest/gtest.h>

#include "velogrow/core/utf8.hpp"

namespace velogrow {
namespace {

TEST(Utf8, AcceptsTextOfEveryLength) {
  EXPECT_TRUE(is_utf8(""));
  EXPECT_TRUE(is_utf8("region"));
  EXPECT_TRUE(is_utf8("\xc3\xbc"));             // u-umlaut, 2 bytes
  EXPECT_TRUE(is_utf8("\xe2\x82\xac"));         // euro sign, 3 bytes
  EXPECT_TRUE(is_utf8("\xf0\x9f\x8d\x85"));     // tomato emoji, 4 bytes
  EXPECT_TRUE(is_utf8("\xf4\x8f\xbf\xbf"));     // U+10FFFF, the last code point
  EXPECT_TRUE(is_utf8(std::string("a\0b", 3))); // NUL is a character
}

TEST(Utf8, RefusesMalformedBytes) {
  EXPECT_FALSE(is_utf8("\xff\xfe"));         // never in UTF-8
  EXPECT_FALSE(is_utf8("\x80"));             // a continuation byte alone
  EXPECT_FALSE(is_utf8("\xc3"));             // cut short
  EXPECT_FALSE(is_utf8("ab\xe2\x82"));       // cut short at the end
  EXPECT_FALSE(is_utf8("\xc3\x28"));         // second byte not a continuation
  EXPECT_FALSE(is_utf8("\xc0\xaf"));         // overlong '/'
  EXPECT_FALSE(is_utf8("\xe0\x80\xaf"));     // overlong, 3 bytes
  EXPECT_FALSE(is_utf8("\xf0\x80\x80\xaf")); // overlong, 4 bytes
  EXPECT_FALSE(is_utf8("\xed\xa0\x80"));     // a surrogate (U+D800)
  EXPECT_FALSE(is_utf8("\xf4\x90\x80\x80")); // past U+10FFFF
  EXPECT_FALSE(is_utf8("\xf8\x88\x80\x80\x80"));
}

} // namespace
} // namespace velogrow
