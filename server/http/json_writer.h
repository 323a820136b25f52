// JsonWriter: builds one JSON text (RFC 8259) for the dashboard's endpoints. Numbers are
// written with 17 significant digits (a double reads back bit-identical); NaN and ±Inf, which
// JSON cannot carry, are written as null. Strings are escaped (quote, backslash, control
// characters as \u00XX); bytes >= 0x80 pass through, so UTF-8 input stays UTF-8.
//
// Usage: w.BeginObject(); w.Key("a"); w.Number(1); w.EndObject(); w.str().
// Commas are inserted by the writer; the caller keeps Begin/End balanced and calls Key() before
// every value inside an object (a mistake gives invalid JSON, which the tests parse and would
// catch). Not thread-safe; one writer per response.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/formats/json_syntax.h"

namespace bpmcal::server::http {

class JsonWriter {
 public:
  void BeginObject();
  void EndObject();
  void BeginArray();
  void EndArray();
  void Key(std::string_view key);
  void String(std::string_view value);
  void Number(double value);  // null when not finite
  void Int(int64_t value);
  void Bool(bool value);
  void Null();
  // An already-encoded JSON value (e.g. protobuf's JSON of a message), written as is.
  void Raw(std::string_view json);

  // Key + value shorthands.
  void Field(std::string_view key, std::string_view value) { Key(key), String(value); }
  void Field(std::string_view key, const char* value) { Key(key), String(value); }
  void FieldNumber(std::string_view key, double value) { Key(key), Number(value); }
  void FieldInt(std::string_view key, int64_t value) { Key(key), Int(value); }
  void FieldBool(std::string_view key, bool value) { Key(key), Bool(value); }
  void NumberArray(std::string_view key, const std::vector<double>& values);
  template <typename Range>
  void NumberArrayOf(std::string_view key, const Range& values) {
    Key(key);
    BeginArray();
    for (double v : values) Number(v);
    EndArray();
  }

  const std::string& str() const { return out_; }

 private:
  void Separate();  // the comma before a value that is not the first of its container
  std::string out_;
  std::vector<bool> first_;  // per open container: no value written yet
  bool after_key_ = false;
};

// `s` as a JSON string literal, quotes included (common/formats/json_syntax.h). Pure.
using ::bpmcal::JsonQuote;

}  // namespace bpmcal::server::http
