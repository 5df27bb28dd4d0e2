#include "femdem/io/json.hpp"

#include <fmt/format.h>

#include <cmath>

namespace femdem::io {

std::string json_escape(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", int(c));
        else o += c;
    }
  }
  return o + "\"";
}

JsonObject& JsonObject::set(std::string key, double value) {
  entries_.emplace_back(std::move(key), value);
  return *this;
}
JsonObject& JsonObject::set(std::string key, long long value) {
  entries_.emplace_back(std::move(key), value);
  return *this;
}
JsonObject& JsonObject::set(std::string key, std::string value) {
  entries_.emplace_back(std::move(key), std::move(value));
  return *this;
}
JsonObject& JsonObject::set(std::string key, bool value) {
  entries_.emplace_back(std::move(key), value);
  return *this;
}
JsonObject& JsonObject::set(std::string key, JsonObject value) {
  entries_.emplace_back(std::move(key), std::move(value));
  return *this;
}

std::string JsonObject::dump(int indent) const {
  const std::string pad(std::size_t(indent + 2), ' '), end_pad(std::size_t(indent), ' ');
  std::string o = "{\n";
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const auto& [k, v] = entries_[i];
    o += pad + json_escape(k) + ": ";
    if (const double* d = std::get_if<double>(&v)) o += std::isfinite(*d) ? fmt::format("{:.17g}", *d) : "null";
    else if (const long long* n = std::get_if<long long>(&v)) o += std::to_string(*n);
    else if (const std::string* s = std::get_if<std::string>(&v)) o += json_escape(*s);
    else if (const bool* b = std::get_if<bool>(&v)) o += *b ? "true" : "false";
    else o += std::get<JsonObject>(v).dump(indent + 2);
    o += i + 1 < entries_.size() ? ",\n" : "\n";
  }
  return o + end_pad + "}";
}

}  // namespace femdem::io
