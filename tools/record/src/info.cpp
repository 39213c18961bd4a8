#include "info.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <map>

#include "pendant/mcap/reader.hpp"

namespace pendant::record {

FileSummary summarize(std::span<const std::uint8_t> file) {
  std::map<std::uint16_t, std::vector<std::uint64_t>> times;
  const auto r = mcap::read(file, [&](const mcap::ChannelInfo& c, const mcap::MessageView& m) {
    times[c.id].push_back(m.log_time);
  });
  FileSummary s;
  s.messages = r.messages;
  s.chunks = r.chunks;
  s.complete = r.complete;
  s.truncated = r.truncated;
  s.error = r.error;
  for (const auto& [id, c] : r.channels) {
    ChannelSummary cs;
    cs.topic = c.topic;
    if (auto it = r.schemas.find(c.schema_id); it != r.schemas.end()) cs.schema = it->second.name;
    auto& t = times[id];
    cs.messages = t.size();
    if (!t.empty()) {
      cs.first_ns = t.front();
      cs.last_ns = t.back();
      s.start_ns = s.start_ns == 0 ? t.front() : std::min(s.start_ns, t.front());
      s.end_ns = std::max(s.end_ns, t.back());
    }
    if (t.size() >= 2) {
      std::vector<double> d;
      d.reserve(t.size() - 1);
      for (std::size_t i = 1; i < t.size(); ++i)
        d.push_back(static_cast<double>(t[i] - t[i - 1]) * 1e-6);
      cs.max_gap_ms = *std::max_element(d.begin(), d.end());
      std::vector<double> sorted = d;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                       sorted.end());
      cs.median_period_ms = sorted[sorted.size() / 2];
      cs.gaps = static_cast<std::uint64_t>(std::count_if(
          d.begin(), d.end(), [&](double x) { return x > 3.0 * cs.median_period_ms; }));
      cs.rate_hz =
          static_cast<double>(t.size() - 1) / (static_cast<double>(t.back() - t.front()) * 1e-9);
    }
    s.channels.push_back(cs);
  }
  return s;
}

std::string to_text(const FileSummary& s) {
  std::string o;
  char line[512];
  const double span =
      s.end_ns > s.start_ns ? static_cast<double>(s.end_ns - s.start_ns) * 1e-9 : 0.0;
  std::snprintf(
      line, sizeof line, "%s, %llu messages in %llu chunks, %.3f s of log time%s%s\n",
      s.complete
          ? "complete"
          : (s.truncated ? "cut short (no summary: reads to the last whole record)" : "incomplete"),
      static_cast<unsigned long long>(s.messages), static_cast<unsigned long long>(s.chunks), span,
      s.error.empty() ? "" : ", error: ", s.error.c_str());
  o += line;
  std::snprintf(line, sizeof line, "%-36s %9s %9s %10s %10s %6s %9s\n", "topic", "messages",
                "rate Hz", "median ms", "max gap ms", "gaps", "span s");
  o += line;
  for (const auto& c : s.channels) {
    std::snprintf(
        line, sizeof line, "%-36s %9llu %9.1f %10.3f %10.3f %6llu %9.3f\n", c.topic.c_str(),
        static_cast<unsigned long long>(c.messages), c.rate_hz, c.median_period_ms, c.max_gap_ms,
        static_cast<unsigned long long>(c.gaps),
        c.last_ns > c.first_ns ? static_cast<double>(c.last_ns - c.first_ns) * 1e-9 : 0.0);
    o += line;
  }
  return o;
}

std::string to_json(const FileSummary& s) {
  nlohmann::json j;
  j["messages"] = s.messages;
  j["chunks"] = s.chunks;
  j["complete"] = s.complete;
  j["truncated"] = s.truncated;
  j["error"] = s.error;
  j["start_ns"] = s.start_ns;
  j["end_ns"] = s.end_ns;
  for (const auto& c : s.channels) {
    j["channels"][c.topic] = {
        {"schema", c.schema},         {"messages", c.messages},
        {"first_ns", c.first_ns},     {"last_ns", c.last_ns},
        {"rate_hz", c.rate_hz},       {"median_period_ms", c.median_period_ms},
        {"max_gap_ms", c.max_gap_ms}, {"gaps", c.gaps}};
  }
  return j.dump(2);
}

}  // namespace pendant::record
