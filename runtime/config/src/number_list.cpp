#include "pendant/config/number_list.hpp"

#include <charconv>
#include <cmath>
#include <string>

namespace pendant::config {

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}
}  // namespace

std::vector<double> parse_number_list(std::string_view text, std::string_view what,
                                      std::size_t expected) {
  const std::string head = std::string(what) + ": '" + std::string(text) + "': ";
  std::vector<double> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item =
        trim(text.substr(start, comma == std::string_view::npos ? text.npos : comma - start));
    double v = 0.0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || r.ec != std::errc{} || r.ptr != item.data() + item.size() ||
        !std::isfinite(v)) {
      throw ConfigError(head + "'" + std::string(item) + "' is not a finite number");
    }
    out.push_back(v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (expected != 0 && out.size() != expected) {
    throw ConfigError(head + "needs " + std::to_string(expected) +
                      " comma-separated numbers, got " + std::to_string(out.size()));
  }
  return out;
}

}  // namespace pendant::config
