// Validated configuration reading on top of yaml-cpp.
//
// Every error names the file, the field (as a dotted path) and the offending value, e.g.
//   deploy/config/model.yaml: platform.mass_kg: -4.06: must be > 0
// Configuration is read once while a process configures itself; nothing here is meant for a
// real-time loop. All functions that can fail throw pendant::config::ConfigError.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pendant::config {

/// Thrown for any invalid configuration: missing file, YAML syntax error, unknown key, wrong type,
/// out-of-range value. what() is a complete, user-facing message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One YAML mapping (or the document root) together with where it came from.
class ConfigNode {
 public:
  /// Reads and parses a YAML file. @throws ConfigError if the file is missing or not valid YAML.
  static ConfigNode load_file(const std::string& path);
  /// Parses YAML text; `source` names it in error messages (a file name, "<defaults>", ...).
  /// @throws ConfigError on a syntax error.
  static ConfigNode parse(std::string_view text, std::string source);
  /// An empty mapping: every lookup falls back to its default.
  static ConfigNode empty(std::string source);

  const std::string& source() const { return source_; }
  /// Dotted path of this node from the document root ("" for the root).
  const std::string& path() const { return path_; }
  /// "<path>.<key>" (or "<key>" at the root).
  std::string field(std::string_view key) const;

  bool has(std::string_view key) const;
  /// The child mapping `key`; an empty mapping when absent. @throws ConfigError if not a mapping.
  ConfigNode child(std::string_view key) const;

  /// Rejects keys other than `allowed`. @throws ConfigError naming the first unknown key.
  void check_keys(std::initializer_list<std::string_view> allowed) const;
  void check_keys(const std::vector<std::string>& allowed) const;
  /// Keys of this mapping, in file order.
  std::vector<std::string> keys() const;

  /// Scalar value of `key`, or `fallback` when absent. @throws ConfigError on a wrong type.
  template <typename T>
  T get(std::string_view key, const T& fallback) const;
  /// Scalar value of `key`. @throws ConfigError when absent or of a wrong type.
  template <typename T>
  T require(std::string_view key) const;
  /// A list of numbers; `expected_size` 0 means any length. @throws ConfigError on a wrong type,
  /// a wrong length, or a non-finite entry.
  std::vector<double> get_vector(std::string_view key, const std::vector<double>& fallback,
                                 std::size_t expected_size = 0) const;

  /// A finite number satisfying `ok`; `rule` says what is required ("must be > 0").
  double get_checked(std::string_view key, double fallback, const std::function<bool(double)>& ok,
                     std::string_view rule) const;
  double get_positive(std::string_view key, double fallback) const;
  double get_non_negative(std::string_view key, double fallback) const;
  /// One of `choices`. @throws ConfigError listing the valid choices.
  std::string get_choice(std::string_view key, const std::string& fallback,
                         std::initializer_list<std::string_view> choices) const;

  /// Throws ConfigError "<source>: <field>: <value>: <reason>".
  [[noreturn]] void fail(std::string_view key, std::string_view value,
                         std::string_view reason) const;
  /// Throws ConfigError for the value currently stored at `key`.
  [[noreturn]] void fail_at(std::string_view key, std::string_view reason) const;

  const YAML::Node& yaml() const { return node_; }

 private:
  ConfigNode(YAML::Node node, std::string source, std::string path);
  YAML::Node lookup(std::string_view key) const;
  std::string value_text(std::string_view key) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;
};

// ---- template definitions ----

template <typename T>
T ConfigNode::get(std::string_view key, const T& fallback) const {
  if (!has(key)) return fallback;
  return require<T>(key);
}

template <typename T>
T ConfigNode::require(std::string_view key) const {
  if (!has(key)) fail(key, "<missing>", "is required");
  const YAML::Node value = lookup(key);
  if (!value.IsScalar()) fail_at(key, "must be a single value");
  try {
    return value.as<T>();
  } catch (const YAML::Exception&) {
    if constexpr (std::is_same_v<T, bool>) {
      fail_at(key, "must be true or false");
    } else if constexpr (std::is_integral_v<T>) {
      fail_at(key, "must be an integer");
    } else if constexpr (std::is_floating_point_v<T>) {
      fail_at(key, "must be a number");
    } else {
      fail_at(key, "has the wrong type");
    }
  }
}

}  // namespace pendant::config
