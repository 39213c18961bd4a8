// The loop's end-to-end latency in a recording: for every MotorThrusts sample (esc_output's output,
// the chain's last hop), its publish time minus the publish time of the sensor sample it derives
// from (header.upstream_published[0], the in-band trace of idl/header.idl). One host, one clock.
//   pendant_recorder_latency FILE  ->  JSON {"samples", "p50_us", "p90_us", "p99_us", "max_us"}
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <vector>

#include "pendant/metrics/percentile.hpp"
#include "pendant/replay/load.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: pendant_recorder_latency FILE.mcap\n");
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  pendant::replay::LoadReport report;
  const auto run = pendant::replay::load(bytes, report);
  std::vector<double> us;
  for (const auto& t : run.thrusts) {
    const auto& h = t.msg.header;
    if (h.upstream_count == 0 || h.upstream_published[0] == 0 ||
        h.timestamp < h.upstream_published[0])
      continue;
    us.push_back(static_cast<double>(h.timestamp - h.upstream_published[0]) * 1e-3);
  }
  std::sort(us.begin(), us.end());
  auto q = [&](double p) { return us.empty() ? 0.0 : pendant::metrics::percentile_sorted(us, p); };
  nlohmann::json j{{"samples", us.size()},
                   {"p50_us", q(50)},
                   {"p90_us", q(90)},
                   {"p99_us", q(99)},
                   {"max_us", us.empty() ? 0.0 : us.back()}};
  std::cout << j.dump() << "\n";
  return us.empty() ? 1 : 0;
}
