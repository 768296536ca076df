// The strict JSON reader: values, decoded strings, source locations, and the place and wording
// of every syntax error.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "para/io/json.hpp"

namespace para {
namespace {

using json::Type;
using json::Value;

/// Parses text that must be rejected; checks "SRC:LINE:COL: expected" and the given words.
void expect_parse_error(const std::string& text, int line, int column,
                        const std::vector<std::string>& words = {}) {
  try {
    json::parse(text, "src.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const json::ParseError& e) {
    const std::string msg = e.what();
    const std::string prefix =
        "src.json:" + std::to_string(line) + ":" + std::to_string(column) + ": expected";
    EXPECT_EQ(msg.rfind(prefix, 0), 0u) << "message: " << msg << "\nwanted prefix: " << prefix;
    EXPECT_EQ(e.location().line, line) << msg;
    EXPECT_EQ(e.location().column, column) << msg;
    for (const auto& w : words)
      EXPECT_NE(msg.find(w), std::string::npos) << "message: " << msg << "\nmissing: " << w;
  }
}

TEST(Json, ParsesEveryType) {
  const Value v = json::parse(R"({"a": [1, -2.5e3, true, false, null, "x"], "b": {}, "c": []})", "t");
  ASSERT_TRUE(v.is_object());
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v.key(0), "a");
  EXPECT_EQ(v.key(2), "c");
  const Value& a = *v.find("a");
  ASSERT_TRUE(a.is_array());
  ASSERT_EQ(a.size(), 6u);
  EXPECT_EQ(a.items()[0].as_number(), 1.0);
  EXPECT_EQ(a.items()[1].as_number(), -2500.0);
  EXPECT_TRUE(a.items()[2].as_bool());
  EXPECT_FALSE(a.items()[3].as_bool());
  EXPECT_TRUE(a.items()[4].is_null());
  EXPECT_EQ(a.items()[5].as_string(), "x");
  EXPECT_TRUE(v.find("b")->is_object());
  EXPECT_EQ(v.find("b")->size(), 0u);
  EXPECT_TRUE(v.find("c")->is_array());
  EXPECT_EQ(v.find("missing"), nullptr);
  EXPECT_EQ(v.find_index("c"), 2);
  EXPECT_THROW(a.items()[0].as_string(), std::logic_error);
}

TEST(Json, Numbers) {
  const Value v = json::parse("[0, -0, 12, 12.0, 1e2, 1.5E-2, -3.25e+1, 123456789012]", "t");
  const auto& x = v.items();
  EXPECT_EQ(x[0].as_number(), 0.0);
  EXPECT_TRUE(std::signbit(x[1].as_number()));
  EXPECT_EQ(x[2].as_number(), 12.0);
  EXPECT_TRUE(x[2].is_integer());
  EXPECT_FALSE(x[3].is_integer());
  EXPECT_FALSE(x[4].is_integer());
  EXPECT_EQ(x[4].as_number(), 100.0);
  EXPECT_DOUBLE_EQ(x[5].as_number(), 0.015);
  EXPECT_DOUBLE_EQ(x[6].as_number(), -32.5);
  EXPECT_EQ(x[7].as_number(), 123456789012.0);
}

TEST(Json, StringEscapesDecodeToUtf8) {
  const Value v =
      json::parse(R"(["a\"b\\c\/d\b\f\n\r\t", "\u00e9\u20AC", "\ud83d\ude00", "\u0041", "h\u00e9"])", "t");
  const auto& s = v.items();
  EXPECT_EQ(s[0].as_string(), "a\"b\\c/d\b\f\n\r\t");
  EXPECT_EQ(s[1].as_string(), "\xC3\xA9\xE2\x82\xAC");  // é €
  EXPECT_EQ(s[2].as_string(), "\xF0\x9F\x98\x80");      // U+1F600 from a surrogate pair
  EXPECT_EQ(s[3].as_string(), "A");
  EXPECT_EQ(s[4].as_string(), "h\xC3\xA9");
  // Raw UTF-8 passes through.
  EXPECT_EQ(json::parse("\"\xC3\xA9t\xC3\xA9\"", "t").as_string(), "\xC3\xA9t\xC3\xA9");
}

TEST(Json, ValuesKeepLineAndColumn) {
  const std::string text =
      "{\n"
      "  \"time\": {\"t_end\": 10},\n"
      "  \"list\": [\n"
      "    1,\n"
      "\t\"x\"\n"
      "  ]\n"
      "}\n";
  const Value v = json::parse(text, "t");
  EXPECT_EQ(v.location().line, 1);
  EXPECT_EQ(v.location().column, 1);
  EXPECT_EQ(v.key_location(0).line, 2);
  EXPECT_EQ(v.key_location(0).column, 3);
  const Value& time = *v.find("time");
  EXPECT_EQ(time.location().line, 2);
  EXPECT_EQ(time.location().column, 11);
  EXPECT_EQ(time.find("t_end")->location().column, 21);
  const Value& list = *v.find("list");
  EXPECT_EQ(list.location().line, 3);
  EXPECT_EQ(list.items()[0].location().line, 4);
  EXPECT_EQ(list.items()[0].location().column, 5);
  EXPECT_EQ(list.items()[1].location().line, 5);
  EXPECT_EQ(list.items()[1].location().column, 2);  // a tab is one column
}

TEST(Json, ColumnsCountCharactersNotBytes) {
  // [ " é " , _ 1  → the 1 is the 7th character (é is 2 bytes).
  const Value v = json::parse("[\"\xC3\xA9\", 1]", "t");
  EXPECT_EQ(v.items()[1].location().column, 7);
}

TEST(Json, ByteOrderMarkIsSkipped) {
  EXPECT_EQ(json::parse("\xEF\xBB\xBF[1]", "t").size(), 1u);
}

TEST(Json, StructuralErrors) {
  expect_parse_error(R"({"a": 1,})", 1, 9, {"string key", "trailing commas"});
  expect_parse_error("[1, 2,]", 1, 7, {"trailing commas"});
  expect_parse_error("{\n  \"a\" 1\n}", 2, 7, {"':'", "\"a\"", "found '1'"});
  expect_parse_error(R"({"a": 1 "b": 2})", 1, 9, {"',' or '}'"});
  expect_parse_error("[1 2]", 1, 4, {"',' or ']'"});
  expect_parse_error("{1: 2}", 1, 2, {"string key"});
  expect_parse_error("[1, 2", 1, 6, {"',' or ']'", "end of the input"});
  expect_parse_error("1 2", 1, 3, {"end of the input"});
  expect_parse_error("", 1, 1, {"a value"});
  expect_parse_error("  \n ", 2, 2, {"a value"});
  expect_parse_error(R"({"a": 1, "a": 2})", 1, 10, {"\"a\" is repeated", "line 1, column 2"});
}

TEST(Json, LiteralAndNumberErrors) {
  expect_parse_error("NaN", 1, 1, {"a value", "'NaN'"});
  expect_parse_error("[Infinity]", 1, 2, {"'Infinity'"});
  expect_parse_error("tru", 1, 1, {"'tru'"});
  expect_parse_error("[01]", 1, 3, {"leading zeros"});
  expect_parse_error("1.", 1, 3, {"digit after the decimal point"});
  expect_parse_error(".5", 1, 1, {"a value"});
  expect_parse_error("+1", 1, 1, {"a value"});
  expect_parse_error("[-]", 1, 3, {"digit after '-'"});
  expect_parse_error("1e+", 1, 4, {"exponent"});
  expect_parse_error("[1, 1e400]", 1, 5, {"range of a double", "1e400"});
  expect_parse_error("// note\n1", 1, 1, {"comments are not allowed"});
}

TEST(Json, StringErrors) {
  expect_parse_error("[\"abc", 1, 6, {"'\"'", "line 1, column 2"});
  expect_parse_error("[\"ab\ncd\"]", 1, 5, {"line break", "\\n"});
  expect_parse_error("\"a\tb\"", 1, 3, {"control characters"});
  expect_parse_error(R"("a\x")", 1, 4, {"an escape", "'x'"});
  expect_parse_error(R"("\u12G4")", 1, 6, {"4 hex digits"});
  expect_parse_error(R"("\ud800")", 1, 8, {"low surrogate"});
  expect_parse_error(R"("\ud800\u0041")", 1, 8, {"low surrogate", "\\u0041"});
  expect_parse_error(R"("\udc00")", 1, 2, {"high surrogate"});
  expect_parse_error("\"\xFF\"", 1, 2, {"UTF-8"});
  expect_parse_error("\"\xC3(\"", 1, 2, {"UTF-8"});         // truncated two-byte sequence
  expect_parse_error("\"\xE0\x80\x80\"", 1, 2, {"UTF-8"});  // overlong
  expect_parse_error("\"\xED\xA0\x80\"", 1, 2, {"UTF-8"});  // encoded surrogate
}

TEST(Json, NestingIsLimited) {
  const int n = json::kMaxDepth;
  EXPECT_NO_THROW(json::parse(std::string(n, '[') + std::string(n, ']'), "t"));
  expect_parse_error(std::string(n + 1, '[') + std::string(n + 1, ']'), 1, n + 1, {"nested"});
}

TEST(Json, UnreadableFileIsNamed) {
  try {
    json::parse_file("/nonexistent/scene.json");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace para
