// pendant-record: records every Pendant topic into MCAP (see tools/record/README.md).
//   pendant-record --out run.mcap [--max-size-mb N] [--max-duration-s S] [--dds ...]
//   pendant-record --info run.mcap [--json]
// Two threads: this one takes samples from DDS (raw CDR, as received) into a bounded queue; a
// writer thread chunks, compresses and writes them. Nothing here blocks the DDS side: a full queue
// drops and counts.
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <thread>

#include "info.hpp"
#include "pendant/dds/dds.hpp"
#include "pendant/dds/raw_reader.hpp"
#include "pendant/rt/clock.hpp"
#include "recording.hpp"
#include "topics.hpp"

namespace {

using namespace pendant;

std::vector<std::uint8_t> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

int main(int argc, char** argv) {
  dds::StopOnSignal stop;
  CLI::App app("pendant-record: every Pendant topic into MCAP (mcap.dev)");
  std::string info_file;
  bool json = false;
  record::RecordingOptions ro;
  std::string out = "run.mcap";
  double max_size_mb = 0.0, max_duration_s = 0.0, flush_s = 0.5;
  std::size_t chunk_kb = 256, queue_slots = 4096;
  int nice = 10;
  bool no_sync = false;
  std::string stats_file;
  std::vector<std::string> only;
  dds::ParticipantOptions po;
  po.name = "pendant-record";
  po.security.identity = "recorder";  // in secure mode: pendant-security's recorder identity
  app.add_option("--info", info_file,
                 "print what FILE holds (channels, counts, rates, gaps, span) and exit");
  app.add_flag("--json", json, "with --info: JSON instead of a table");
  app.add_option("--out", out, "file to write (rotation: <stem>-001<ext>, ...)")
      ->capture_default_str();
  app.add_option("--max-size-mb", max_size_mb, "rotate when a file reaches this size (0: never)")
      ->capture_default_str();
  app.add_option("--max-duration-s", max_duration_s, "rotate after this long (0: never)")
      ->capture_default_str();
  app.add_option("--chunk-kb", chunk_kb, "uncompressed KiB per MCAP chunk")->capture_default_str();
  app.add_option("--flush-s", flush_s, "close a chunk at most this old: what a crash can lose")
      ->capture_default_str();
  app.add_option("--queue", queue_slots,
                 "samples buffered between the DDS and writer threads (2 KiB each)")
      ->capture_default_str();
  app.add_option("--nice", nice, "scheduling niceness of the recorder (the loop goes first)")
      ->capture_default_str();
  app.add_flag("--no-sync", no_sync,
               "no writeback started after each chunk nor fdatasync at a file's end (a crash of "
               "the process loses nothing either way; power loss may)");
  app.add_option("--topics", only, "record only these topics (comma-separated; default: every one)")
      ->delimiter(',');
  app.add_option("--stats", stats_file,
                 "at exit, write per-topic received/written counts here (JSON)");
  dds::add_cli_options(app, po);
  CLI11_PARSE(app, argc, argv);

  try {
    if (!info_file.empty()) {
      const auto bytes = read_file(info_file);
      const auto s = record::summarize(bytes);
      std::cout << (json ? record::to_json(s) + "\n" : record::to_text(s));
      return s.error.empty() ? 0 : 1;
    }
    if (nice != 0) setpriority(PRIO_PROCESS, 0, nice);  // before any thread: all inherit it
    ro.out = out;
    if (out.ends_with('/') || std::filesystem::is_directory(out)) {
      // A directory: one file per start, named by the UTC start time (a vehicle's log folder).
      const std::time_t now = std::time(nullptr);
      char name[64];
      std::strftime(name, sizeof name, "pendant-%Y%m%dT%H%M%SZ.mcap", std::gmtime(&now));
      ro.out = std::filesystem::path(out) / name;
    }
    ro.max_bytes = static_cast<std::uint64_t>(max_size_mb * 1024.0 * 1024.0);
    ro.max_duration_ns = static_cast<std::uint64_t>(max_duration_s * 1e9);
    ro.chunk_size = chunk_kb * 1024;
    ro.flush_interval_ns = static_cast<std::uint64_t>(flush_s * 1e9);
    ro.sync = !no_sync;
    auto topics = record::recorded_topics();
    if (!only.empty()) {
      std::vector<record::RecordedTopic> kept;
      for (const auto& name : only) {
        const auto it = std::find_if(topics.begin(), topics.end(),
                                     [&](const auto& t) { return t.topic == name; });
        if (it == topics.end())
          throw std::invalid_argument("--topics: unknown topic '" + name + "'");
        kept.push_back(*it);
      }
      topics = kept;
    }
    record::Recording recording(ro, topics);
    record::SampleQueue queue(queue_slots);

    dds::Participant participant(po);
    dds::RawReaders raw(participant);
    // 256 samples of history per reader (0.5 s at 500 Hz): the niced recorder may fall behind the
    // loop for that long without losing a sample.
    for (const auto& t : topics) raw.add(*t.ops, t.topic, t.profile, 256);
    std::vector<std::uint64_t> received(topics.size(), 0);
    std::uint64_t dropped_full = 0, dropped_oversize = 0;

    std::atomic<bool> done{false};
    std::string writer_error;
    std::thread writer([&] {
      try {
        for (;;) {
          const bool finishing = done.load();
          int n = 0;
          while (const auto* s = queue.front()) {
            recording.write(s->channel, s->log_time, std::span(s->data.data(), s->size));
            queue.pop();
            if (++n == 256) break;
          }
          recording.tick(rt::monotonic_ns());
          if (n == 0) {
            if (finishing) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
          }
        }
        recording.close();
      } catch (const std::exception& e) {
        writer_error = e.what();
        raw.stop();
      }
    });

    std::array<std::uint8_t, record::SampleQueue::kSlotBytes> scratch{};
    std::fprintf(stderr, "pendant-record: recording %zu topics (%s, domain %u) into %s\n",
                 topics.size(), std::string(dds::to_string(participant.vendor())).c_str(),
                 participant.domain(), ro.out.c_str());
    while (!stop.requested() &&
           raw.wait(std::chrono::milliseconds(100)) != dds::WaitResult::kStopped) {
      for (std::size_t r = 0; r < raw.size(); ++r) {
        for (;;) {
          auto* slot = queue.begin_push();
          std::span<std::uint8_t> into = slot ? std::span(slot->data) : std::span(scratch);
          const std::size_t n = raw.take(r, into);
          if (n == 0) break;
          ++received[r];
          if (n > into.size()) {
            ++dropped_oversize;
          } else if (slot == nullptr) {
            ++dropped_full;
          } else {
            slot->channel = static_cast<std::uint16_t>(r);
            slot->size = static_cast<std::uint32_t>(n);
            slot->log_time = rt::monotonic_ns();
            queue.commit_push();
          }
        }
      }
    }
    done = true;
    writer.join();
    if (!writer_error.empty()) throw std::runtime_error(writer_error);

    nlohmann::json j;
    for (std::size_t i = 0; i < topics.size(); ++i) {
      j["channels"][std::string(topics[i].topic)] = {{"received", received[i]},
                                                     {"written", recording.written()[i]},
                                                     {"lost", raw.status(i).samples_lost}};
    }
    j["dropped_queue_full"] = dropped_full;
    j["dropped_oversize"] = dropped_oversize;
    j["bytes"] = recording.bytes();
    for (const auto& f : recording.files()) j["files"].push_back(f.string());
    if (!stats_file.empty()) std::ofstream(stats_file) << j.dump(2) << "\n";
    std::fprintf(
        stderr,
        "pendant-record: %llu bytes in %zu file(s), %llu dropped (queue full), %llu oversize\n",
        static_cast<unsigned long long>(recording.bytes()), recording.files().size(),
        static_cast<unsigned long long>(dropped_full),
        static_cast<unsigned long long>(dropped_oversize));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pendant-record: %s\n", e.what());
    return 1;
  }
}
