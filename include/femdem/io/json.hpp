#pragma once
/// \file io/json.hpp
/// A small JSON writer for summary.json: objects with string, number and nested-object values.
/// Non-finite numbers are written as null (JSON has no NaN).
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace femdem::io {

class JsonObject {
 public:
  JsonObject& set(std::string key, double value);
  JsonObject& set(std::string key, long long value);
  JsonObject& set(std::string key, int value) { return set(std::move(key), static_cast<long long>(value)); }
  JsonObject& set(std::string key, std::string value);
  JsonObject& set(std::string key, const char* value) { return set(std::move(key), std::string(value)); }
  JsonObject& set(std::string key, bool value);
  JsonObject& set(std::string key, JsonObject value);
  [[nodiscard]] std::string dump(int indent = 0) const;

 private:
  using Value = std::variant<double, long long, std::string, bool, JsonObject>;
  std::vector<std::pair<std::string, Value>> entries_;
};

[[nodiscard]] std::string json_escape(std::string_view s);

}  // namespace femdem::io
