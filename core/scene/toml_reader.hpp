// Reading TOML input (scenes, sweeps) with errors that name the key, the value and what is allowed:
// a schema of the keys each table may hold, typed getters with ranges, and --set overrides.
#pragma once

#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <toml++/toml.h>
#include <vector>

namespace dustagg {

struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The keys each table may hold ("" is the root); anything else is an error, never silently ignored.
using TomlSchema = std::map<std::string, std::set<std::string>>;


inline std::string joined(const std::set<std::string>& keys) {
  std::string out;
  for (const std::string& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

inline void check_keys(const toml::table& table, const std::string& section, const TomlSchema& schema) {
  const auto& allowed = schema.at(section);
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    const std::string full = section.empty() ? name : section + "." + name;
    if (!allowed.count(name)) throw SceneError(fmt::format("unknown key '{}' (allowed here: {})", full, joined(allowed)));
    if (section.empty() && schema.count(name) && !node.is_table())
      throw SceneError(fmt::format("'{}' must be a table ([{}])", name, name));
    if (section.empty() && schema.count(name)) check_keys(*node.as_table(), name, schema);
  }
}

class Reader {
 public:
  // prefix: how messages name this table's keys (e.g. "targets[2]." for an element of an array).
  explicit Reader(const toml::table& root, std::string prefix = "") : root_(root), prefix_(std::move(prefix)) {}
  std::string label(const std::string& path) const { return prefix_ + path; }

  const toml::node* find(const std::string& path) const { return root_.at_path(path).node(); }

  double number(const std::string& path, std::optional<double> fallback, double lo, double hi, const char* unit) const {
    const toml::node* node = find(path);
    if (!node) {
      if (fallback) return *fallback;
      throw SceneError(fmt::format("missing key '{}' ({})", label(path), unit));
    }
    const auto value = node->value<double>();
    if (!value || !(node->is_floating_point() || node->is_integer()))
      throw SceneError(fmt::format("'{}' must be a number ({})", label(path), unit));
    if (!std::isfinite(*value) || *value < lo || *value > hi)
      throw SceneError(fmt::format("'{}' = {} is outside [{}, {}] ({})", label(path), *value, lo, hi, unit));
    return *value;
  }

  std::int64_t integer(const std::string& path, std::optional<std::int64_t> fallback, std::int64_t lo, std::int64_t hi) const {
    const toml::node* node = find(path);
    if (!node) {
      if (fallback) return *fallback;
      throw SceneError(fmt::format("missing key '{}' (an integer)", label(path)));
    }
    if (!node->is_integer()) throw SceneError(fmt::format("'{}' must be an integer", label(path)));
    const std::int64_t value = *node->value<std::int64_t>();
    if (value < lo || value > hi) throw SceneError(fmt::format("'{}' = {} is outside [{}, {}]", label(path), value, lo, hi));
    return value;
  }

  bool boolean(const std::string& path, bool fallback) const {
    const toml::node* node = find(path);
    if (!node) return fallback;
    if (!node->is_boolean()) throw SceneError(fmt::format("'{}' must be true or false", label(path)));
    return *node->value<bool>();
  }

  std::string choice(const std::string& path, std::optional<std::string> fallback, const std::set<std::string>& allowed) const {
    const toml::node* node = find(path);
    if (!node) {
      if (fallback) return *fallback;
      throw SceneError(fmt::format("missing key '{}' (one of: {})", label(path), joined(allowed)));
    }
    if (!node->is_string()) throw SceneError(fmt::format("'{}' must be a string (one of: {})", label(path), joined(allowed)));
    const std::string value = *node->value<std::string>();
    if (!allowed.empty() && !allowed.count(value))
      throw SceneError(fmt::format("'{}' = '{}' is not allowed (one of: {})", label(path), value, joined(allowed)));
    return value;
  }

  std::vector<double> pair(const std::string& path, std::vector<double> fallback, double lo, double hi, const char* unit) const {
    const toml::node* node = find(path);
    if (!node) return fallback;
    const toml::array* array = node->as_array();
    if (!array || array->size() != 2) throw SceneError(fmt::format("'{}' must be a list of two numbers ({})", label(path), unit));
    std::vector<double> out;
    for (const toml::node& item : *array) {
      const auto v = item.value<double>();
      if (!v || !std::isfinite(*v) || *v < lo || *v > hi)
        throw SceneError(fmt::format("'{}' must hold two numbers in [{}, {}] ({})", label(path), lo, hi, unit));
      out.push_back(*v);
    }
    return out;
  }

 private:
  const toml::table& root_;
  std::string prefix_;
};

inline void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(fmt::format("--set '{}' is not KEY=VALUE (e.g. run.steps=100)", assignment));
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("value = " + text);
  } catch (const toml::parse_error&) {
    // A bare word is taken as a string (--set run.backend=reference).
    parsed = toml::parse("value = \"" + text + "\"");
  }
  toml::table* table = &root;
  std::size_t from = 0;
  for (std::size_t dot; (dot = path.find('.', from)) != std::string::npos; from = dot + 1) {
    const std::string part = path.substr(from, dot - from);
    if (!table->contains(part)) table->insert(part, toml::table{});
    table = (*table)[part].as_table();
    if (!table) throw SceneError(fmt::format("--set '{}': '{}' is not a table", assignment, part));
  }
  table->insert_or_assign(path.substr(from), *parsed["value"].node());
}


// Parses a file, naming the line of a syntax error.
inline toml::table parse_toml_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SceneError(fmt::format("not valid TOML at line {}: {}", e.source().begin.line, std::string(e.description())));
  }
}

}  // namespace dustagg
