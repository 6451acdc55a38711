// Header-only (shared with sharpmesh-bench-cgal), std only.
//
// A minimal JSON writer for the benchmark's one-line reports, and a reader of numbers
// from the flat one-line reports the benchmark's own child executables print.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <cstdlib>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace sharpmesh::bench {

// An ordered JSON object. Keys keep their insertion order; doubles are printed in the
// shortest form that reads back exactly, non-finite doubles as null.
class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::string_view value);
  JsonObject& add(std::string_view key, const char* value) { return add(key, std::string_view(value)); }
  JsonObject& add(std::string_view key, bool value);
  JsonObject& add(std::string_view key, double value);
  JsonObject& add(std::string_view key, const std::vector<double>& values);
  JsonObject& add(std::string_view key, const JsonObject& value);
  template <std::integral T>
    requires(!std::same_as<T, bool>)
  JsonObject& add(std::string_view key, T value) {
    if constexpr (std::is_signed_v<T>)
      return add_raw(key, std::to_string(static_cast<long long>(value)));
    else
      return add_raw(key, std::to_string(static_cast<unsigned long long>(value)));
  }
  JsonObject& add_null(std::string_view key) { return add_raw(key, "null"); }
  // value must already be valid JSON text.
  JsonObject& add_raw(std::string_view key, std::string_view value);
  // members must be the valid inside of a JSON object (`"a":1,"b":2`), e.g. a child's report.
  JsonObject& append_members(std::string_view members);

  std::string str() const { return "{" + body_ + "}"; }

 private:
  std::string body_;
};

std::string json_quote(std::string_view s);
std::string json_double(double v);

// The number after the first `"key":` in a flat JSON object printed by our own tools,
// or nothing if absent or not a number (null).
std::optional<double> json_number(std::string_view json, std::string_view key);

// Readers of the nested one-line reports of our own tools (`sharpmesh check --json`,
// `sharpmesh mesh --stats`), by text search: enough for reports whose keys we know.
//
// The part of json from the first `"key":` (or `"key": `), or nothing.
std::optional<std::string_view> json_after_key(std::string_view json, std::string_view key);
// The number `key` inside the object `block` (the whole text when block is empty);
// kUnknown (NaN) when absent or null.
double json_number_in(std::string_view json, std::string_view block, std::string_view key);
// A count of `sharpmesh check --json`: `"key":{"count":N,...}` inside block.
double json_count_in(std::string_view json, std::string_view block, std::string_view key);
// The boolean `key` inside `block` (the whole text when block is empty), or nothing.
std::optional<bool> json_bool_in(std::string_view json, std::string_view block, std::string_view key);
// The stage object `"stage": "NAME"` of a `sharpmesh mesh --stats` report (up to its first
// closing brace), or nothing.
std::optional<std::string_view> json_stage_block(std::string_view stats, const std::string& name);

// ---- implementation ----

inline std::string json_quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

inline std::string json_double(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

inline JsonObject& JsonObject::add_raw(std::string_view key, std::string_view value) {
  if (!body_.empty()) body_ += ',';
  body_ += json_quote(key);
  body_ += ':';
  body_ += value;
  return *this;
}

inline JsonObject& JsonObject::append_members(std::string_view members) {
  if (members.empty()) return *this;
  if (!body_.empty()) body_ += ',';
  body_ += members;
  return *this;
}

inline JsonObject& JsonObject::add(std::string_view key, std::string_view value) {
  return add_raw(key, json_quote(value));
}
inline JsonObject& JsonObject::add(std::string_view key, bool value) {
  return add_raw(key, value ? "true" : "false");
}
inline JsonObject& JsonObject::add(std::string_view key, double value) {
  return add_raw(key, json_double(value));
}
inline JsonObject& JsonObject::add(std::string_view key, const std::vector<double>& values) {
  std::string s = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) s += ',';
    s += json_double(values[i]);
  }
  return add_raw(key, s + "]");
}
inline JsonObject& JsonObject::add(std::string_view key, const JsonObject& value) {
  return add_raw(key, value.str());
}

inline std::optional<double> json_number(std::string_view json, std::string_view key) {
  const std::string needle = json_quote(key) + ":";
  const auto pos = json.find(needle);
  if (pos == std::string_view::npos) return std::nullopt;
  const std::string rest(json.substr(pos + needle.size()));
  const char* begin = rest.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) return std::nullopt;
  return v;
}

inline std::optional<std::string_view> json_after_key(std::string_view json, std::string_view key) {
  for (const char* sep : {":", ": "}) {
    const std::string needle = json_quote(key) + sep;
    const auto pos = json.find(needle);
    if (pos != std::string_view::npos) return json.substr(pos);
  }
  return std::nullopt;
}

inline double json_number_in(std::string_view json, std::string_view block, std::string_view key) {
  auto b = block.empty() ? std::optional<std::string_view>(json) : json_after_key(json, block);
  if (!b) return std::numeric_limits<double>::quiet_NaN();
  return json_number(*b, key).value_or(std::numeric_limits<double>::quiet_NaN());
}

inline double json_count_in(std::string_view json, std::string_view block, std::string_view key) {
  auto b = json_after_key(json, block);
  if (!b) return std::numeric_limits<double>::quiet_NaN();
  auto k = json_after_key(b->substr(1), key);
  if (!k) return std::numeric_limits<double>::quiet_NaN();
  return json_number(*k, "count").value_or(std::numeric_limits<double>::quiet_NaN());
}

inline std::optional<bool> json_bool_in(std::string_view json, std::string_view block, std::string_view key) {
  auto b = block.empty() ? std::optional<std::string_view>(json) : json_after_key(json, block);
  if (!b) return std::nullopt;
  auto k = json_after_key(b->substr(block.empty() ? 0 : 1), key);
  if (!k) return std::nullopt;
  const auto colon = k->find(':');
  auto v = k->substr(colon + 1);
  v.remove_prefix(std::min(v.find_first_not_of(' '), v.size()));
  if (v.rfind("true", 0) == 0) return true;
  if (v.rfind("false", 0) == 0) return false;
  return std::nullopt;
}

inline std::optional<std::string_view> json_stage_block(std::string_view stats, const std::string& name) {
  for (const char* sep : {"\"stage\": \"", "\"stage\":\""}) {
    const auto pos = stats.find(std::string(sep) + name + "\"");
    if (pos != std::string_view::npos) return stats.substr(pos, stats.find('}', pos) - pos);
  }
  return std::nullopt;
}

}  // namespace sharpmesh::bench
