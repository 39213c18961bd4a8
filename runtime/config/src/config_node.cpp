#include "pendant/config/config_node.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace pendant::config {

ConfigNode::ConfigNode(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {}

ConfigNode ConfigNode::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

ConfigNode ConfigNode::parse(std::string_view text, std::string source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::ParserException& e) {
    throw ConfigError(source + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": invalid YAML: " + e.msg);
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap())
    throw ConfigError(source + ": the document must be a mapping of keys to values");
  return ConfigNode(root, std::move(source), "");
}

ConfigNode ConfigNode::empty(std::string source) {
  return ConfigNode(YAML::Node(YAML::NodeType::Map), std::move(source), "");
}

std::string ConfigNode::field(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

YAML::Node ConfigNode::lookup(std::string_view key) const {
  // operator[] on a const node never inserts.
  const YAML::Node& n = node_;
  return n[std::string(key)];
}

bool ConfigNode::has(std::string_view key) const {
  const YAML::Node value = lookup(key);
  return value.IsDefined() && !value.IsNull();
}

ConfigNode ConfigNode::child(std::string_view key) const {
  if (!has(key)) return ConfigNode(YAML::Node(YAML::NodeType::Map), source_, field(key));
  const YAML::Node value = lookup(key);
  if (!value.IsMap()) fail_at(key, "must be a mapping of keys to values");
  return ConfigNode(value, source_, field(key));
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) {
    // YAML allows any node as a key ({[a, b]: 1}, an alias of a mapping, ...); a configuration key
    // is a plain name.
    if (!kv.first.IsScalar()) {
      YAML::Emitter e;
      e << YAML::Flow << kv.first;
      throw ConfigError(source_ + ": " + (path_.empty() ? std::string("(top level)") : path_) +
                        ": " + e.c_str() + ": a key must be a plain name");
    }
    out.push_back(kv.first.Scalar());
  }
  return out;
}

void ConfigNode::check_keys(std::initializer_list<std::string_view> allowed) const {
  check_keys(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void ConfigNode::check_keys(const std::vector<std::string>& allowed) const {
  for (const auto& key : keys()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key, value_text(key), "unknown key (known keys here: " + list + ")");
    }
  }
}

std::vector<double> ConfigNode::get_vector(std::string_view key,
                                           const std::vector<double>& fallback,
                                           std::size_t expected_size) const {
  if (!has(key)) return fallback;
  const YAML::Node value = lookup(key);
  if (!value.IsSequence()) fail_at(key, "must be a list of numbers");
  std::vector<double> out;
  for (const auto& item : value) {
    double v = 0.0;
    try {
      v = item.as<double>();
    } catch (const YAML::Exception&) {
      fail_at(key, "must be a list of numbers");
    }
    if (!std::isfinite(v)) fail_at(key, "entries must be finite");
    out.push_back(v);
  }
  if (expected_size != 0 && out.size() != expected_size) {
    fail_at(key, "must have " + std::to_string(expected_size) + " entries, has " +
                     std::to_string(out.size()));
  }
  return out;
}

double ConfigNode::get_checked(std::string_view key, double fallback,
                               const std::function<bool(double)>& ok, std::string_view rule) const {
  const double v = get<double>(key, fallback);
  if (!std::isfinite(v) || !ok(v)) fail_at(key, rule);
  return v;
}

double ConfigNode::get_positive(std::string_view key, double fallback) const {
  return get_checked(
      key, fallback, [](double v) { return v > 0.0; }, "must be > 0");
}

double ConfigNode::get_non_negative(std::string_view key, double fallback) const {
  return get_checked(
      key, fallback, [](double v) { return v >= 0.0; }, "must be >= 0");
}

std::string ConfigNode::get_choice(std::string_view key, const std::string& fallback,
                                   std::initializer_list<std::string_view> choices) const {
  const auto v = get<std::string>(key, fallback);
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
    fail(key, v, "must be one of: " + list);
  }
  return v;
}

std::string ConfigNode::value_text(std::string_view key) const {
  const YAML::Node value = lookup(key);
  if (!value.IsDefined()) return "<missing>";
  if (value.IsScalar()) return value.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << value;
  return e.c_str();
}

void ConfigNode::fail(std::string_view key, std::string_view value, std::string_view reason) const {
  throw ConfigError(source_ + ": " + field(key) + ": " + std::string(value) + ": " +
                    std::string(reason));
}

void ConfigNode::fail_at(std::string_view key, std::string_view reason) const {
  fail(key, value_text(key), reason);
}

}  // namespace pendant::config
