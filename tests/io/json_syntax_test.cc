// The strict JSON syntax check (common/formats/json_syntax.h). Positions are counted by hand in
// each literal (1-based line and column of the offending byte).
#include "common/formats/json_syntax.h"

#include "gtest/gtest.h"

namespace bpmcal {
namespace {

std::string Message(absl::string_view text) {
  const absl::Status st = CheckJsonSyntax(text);
  return st.ok() ? "OK" : std::string(st.message());
}

TEST(CheckJsonSyntax, AcceptsValidJson) {
  EXPECT_EQ(Message(R"({"a": [1, -2.5e+3, 0, true, false, null, "x\"\u00e9\n"], "b": {}})"), "OK");
  EXPECT_EQ(Message("  []\n"), "OK");
  EXPECT_EQ(Message("-0.0"), "OK");
}

TEST(CheckJsonSyntax, RefusesTrailingCommas) {
  EXPECT_EQ(Message("{\"a\": 1,}"), "line 1, column 9: trailing comma before '}'");
  EXPECT_EQ(Message("[1,\n  2,\n]"), "line 3, column 1: trailing comma before ']'");
}

TEST(CheckJsonSyntax, NamesLineAndColumnOfTheFirstError) {
  EXPECT_EQ(Message("{\n  \"a\": 1\n  \"b\": 2\n}"),
            "line 3, column 3: expected ',' or '}', found '\"'");
  EXPECT_EQ(Message("{\"a\" 1}"), "line 1, column 6: expected ':' after the field name, found '1'");
  EXPECT_EQ(Message("{'a': 1}"), "line 1, column 2: expected a \"field name\", found '''");
  EXPECT_EQ(Message("[01]"), "line 1, column 3: numbers may not have leading zeros");
  EXPECT_EQ(Message("[1.]"), "line 1, column 4: expected a digit, found ']'");
  EXPECT_EQ(Message("[NaN]"), "line 1, column 2: expected a value, found 'N'");
  EXPECT_EQ(Message("{\"a\": 1} x"),
            "line 1, column 10: unexpected 'x' after the end of the value");
  EXPECT_EQ(Message("[\"abc"), "line 1, column 6: unterminated string");
  EXPECT_EQ(Message("[\"a\\q\"]"), "line 1, column 5: bad escape \\'q'");
  EXPECT_EQ(Message("// c\n{}"), "line 1, column 1: comments are not JSON");
  EXPECT_EQ(Message(""), "line 1, column 1: empty file (expected a JSON value)");
  EXPECT_EQ(Message("[tru]"), "line 1, column 2: unexpected 't'");
}

TEST(CheckJsonSyntax, DeepNestingIsAnErrorNotACrash) {
  EXPECT_NE(Message(std::string(100000, '[')), "OK");
  EXPECT_EQ(Message(std::string(150, '[') + std::string(150, ']')), "OK");
}

}  // namespace
}  // namespace bpmcal
