#include "platoon/common/validation.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "platoon/common/input_file.h"
#include "test_util.h"

namespace platoon {
namespace {

using testing::ErrorOf;

TEST(ValidationTest, EscapeControlWritesControlCharactersAsEscapes) {
  EXPECT_EQ(EscapeControl(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(EscapeControl("1\r\n2\t3\x1b[0m\x7f"), "1\\r\\n2\\t3\\x1b[0m\\x7f");
  // Printable text, a backslash and UTF-8 stay as they are.
  EXPECT_EQ(EscapeControl("gx = \"6.2\" \\ \xcf\x81"), "gx = \"6.2\" \\ \xcf\x81");
}

// Issue 28: a NUL byte in user text cut the message off (what() is a C string), a CR made the
// terminal show something else.
TEST(ValidationTest, MessagesQuotingUserTextShowItEscaped) {
  const std::string message = ErrorOf([] {
    ThrowInvalid(std::string("field\r", 6), std::string("\"7\0junk\"", 8), "must be a number");
  });
  EXPECT_EQ(message, "field\\r = \"7\\x00junk\" is invalid: must be a number");
  EXPECT_EQ(ErrorOf([] { ParseNumber("gx", std::string("7\0x", 3)); }),
            "gx = \"7\\x00x\" is invalid: must be a number");
}

TEST(InputFileTest, PlainTextDropsALeadingBomAndCrOfCrlf) {
  EXPECT_EQ(PlainText("\xef\xbb\xbfn = 4\r\ngx = 7\r\n"), "n = 4\ngx = 7\n");
  // Only a leading mark, and only a CR before LF.
  EXPECT_EQ(PlainText("a\xef\xbb\xbf\rb\r"), "a\xef\xbb\xbf\rb\r");
  EXPECT_EQ(PlainText(""), "");
}

}  // namespace
}  // namespace platoon
