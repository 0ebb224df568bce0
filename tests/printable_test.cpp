// Bytes from files quoted in messages: control and invalid bytes become \xNN, text stays.
#include <cloudcurves/core/printable.h>
#include <gtest/gtest.h>

using namespace cloudcurves;

TEST(Printable, EscapesControlsAndInvalidBytesOnly) {
  EXPECT_EQ(printable("plain text, 1.5e3"), "plain text, 1.5e3");
  EXPECT_EQ(printable("\x1b[31mred"), "\\x1b[31mred");  // an ANSI colour escape is shown, not run
  EXPECT_EQ(printable(std::string("a\0b\n\t\x7f", 6)), "a\\x00b\\x0a\\x09\\x7f");
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");  // valid UTF-8 stays
  EXPECT_EQ(printable("\xc2\x9b"), "\\xc2\\x9b");    // C1 CSI, an escape on some terminals
  EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");    // not UTF-8
  EXPECT_EQ(printable("\xe2\x82"), "\\xe2\\x82");    // cut short
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");    // overlong
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
}

TEST(Printable, QuotedCutsLongTokens) {
  EXPECT_EQ(quoted_text("abc"), "'abc'");
  EXPECT_EQ(quoted_text("abcdef", 3), "'abc'...");
  EXPECT_EQ(quoted_text("\x1b]0;title\x07", 64), "'\\x1b]0;title\\x07'");
}
