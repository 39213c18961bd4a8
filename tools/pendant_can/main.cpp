// pendant-can: a small DroneCAN tool for people debugging a bus.
//   pendant-can encode rawcommand --node N --priority P --transfer-id T 0,1000,...
//   pendant-can encode status --node N ... --esc-index I
//   pendant-can encode nodestatus --node N --uptime S [--health H --mode M]
//   candump -L vcan0 | pendant-can decode        (also accepts cansend lines: 1004060A#00...)
// encode prints one cansend-format line per frame; decode prints each complete transfer and each
// malformed frame with the reason.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pendant/dronecan/codec.hpp"
#include "pendant/dronecan/decoder.hpp"

namespace dc = pendant::dronecan;

namespace {

void print_frames(const dc::FrameBatch& batch) {
  for (const dc::CanFrame& f : batch.view()) {
    std::printf("%08X#", f.id);
    for (int i = 0; i < f.len; ++i) std::printf("%02X", f.data[i]);
    std::printf("\n");
  }
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

struct ParsedLine {
  dc::CanFrame frame;
  std::uint64_t t_ns = 0;
  bool extended = true;
};

// Accepts "(1700000000.123456) vcan0 1004060A#0003A0..." (candump -L) and "1004060A#0003A0..."
// (cansend). Returns an error text on failure.
std::optional<std::string> parse_line(const std::string& line, ParsedLine& out) {
  std::istringstream in(line);
  std::string tok, frame_tok;
  std::vector<std::string> toks;
  while (in >> tok) toks.push_back(tok);
  if (toks.empty()) return std::string("empty line");
  out.t_ns = 0;
  if (toks[0].front() == '(' && toks[0].back() == ')') {
    const std::string ts = toks[0].substr(1, toks[0].size() - 2);
    const auto dot = ts.find('.');
    try {
      const std::uint64_t sec = std::stoull(ts.substr(0, dot));
      std::uint64_t frac_ns = 0;
      if (dot != std::string::npos) {
        std::string frac = ts.substr(dot + 1);
        frac.resize(9, '0');
        frac_ns = std::stoull(frac);
      }
      out.t_ns = sec * 1'000'000'000u + frac_ns;
    } catch (const std::exception&) {
      return std::string("bad timestamp '" + toks[0] + "'");
    }
  }
  for (const auto& t : toks) {
    if (t.find('#') != std::string::npos) frame_tok = t;
  }
  if (frame_tok.empty()) return std::string("no ID#DATA field");
  const auto hash = frame_tok.find('#');
  const std::string id = frame_tok.substr(0, hash);
  std::string data = frame_tok.substr(hash + 1);
  if (!data.empty() && (data[0] == 'R' || data[0] == 'r')) return std::string("remote frame");
  if (data.find('#') != std::string::npos) return std::string("CAN FD frame");
  if (id.empty() || id.size() > 8) return std::string("bad id '" + id + "'");
  std::uint32_t v = 0;
  for (char c : id) {
    const int d = hex_digit(c);
    if (d < 0) return std::string("bad id '" + id + "'");
    v = v << 4 | static_cast<std::uint32_t>(d);
  }
  out.extended = id.size() == 8;  // cansend: 3 digits = standard, 8 = extended
  if (v & 0x20000000u) return std::string("error frame");
  out.frame.id = v & dc::kExtendedIdMask;
  std::string hexdata;
  for (char c : data) {
    if (c != '.') hexdata += c;
  }
  if (hexdata.size() % 2 != 0 || hexdata.size() > 16) return std::string("bad data '" + data + "'");
  out.frame.len = static_cast<std::uint8_t>(hexdata.size() / 2);
  for (std::size_t i = 0; i < out.frame.len; ++i) {
    const int hi = hex_digit(hexdata[2 * i]);
    const int lo = hex_digit(hexdata[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::string("bad data '" + data + "'");
    out.frame.data[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  return std::nullopt;
}

void print_transfer(const dc::Transfer& t) {
  std::printf("node %u prio %u tid %u frames %u ", t.source_node, t.priority, t.transfer_id,
              t.frame_count);
  switch (t.kind) {
    case dc::MessageKind::kRawCommand: {
      std::printf("uavcan.equipment.esc.RawCommand cmd=[");
      for (int i = 0; i < t.raw_command.count; ++i) {
        std::printf("%s%d", i ? "," : "", t.raw_command.cmd[static_cast<std::size_t>(i)]);
      }
      std::printf("]\n");
      break;
    }
    case dc::MessageKind::kEscStatus: {
      const auto& s = t.esc_status;
      std::printf(
          "uavcan.equipment.esc.Status error_count=%u voltage=%g current=%g temperature=%g "
          "rpm=%d power_rating_pct=%u esc_index=%u\n",
          s.error_count, static_cast<double>(s.voltage_v), static_cast<double>(s.current_a),
          static_cast<double>(s.temperature_k), s.rpm, s.power_rating_pct, s.esc_index);
      break;
    }
    case dc::MessageKind::kNodeStatus: {
      const auto& n = t.node_status;
      std::printf(
          "uavcan.protocol.NodeStatus uptime_sec=%u health=%u mode=%u sub_mode=%u "
          "vendor_specific_status_code=%u\n",
          n.uptime_sec, n.health, n.mode, n.sub_mode, n.vendor_specific_status_code);
      break;
    }
    case dc::MessageKind::kNone:
      std::printf("?\n");
      break;
  }
}

const char* kind_name(dc::MessageKind k) {
  switch (k) {
    case dc::MessageKind::kRawCommand:
      return "uavcan.equipment.esc.RawCommand";
    case dc::MessageKind::kEscStatus:
      return "uavcan.equipment.esc.Status";
    case dc::MessageKind::kNodeStatus:
      return "uavcan.protocol.NodeStatus";
    case dc::MessageKind::kNone:
      break;
  }
  return "?";
}

// Where each partial transfer started, per (source node, type): the line its report names.
class StartLines {
 public:
  void set(const dc::CanFrame& f, std::size_t line) {
    const dc::ParsedId id = dc::parse_id(f.id);
    lines_[key(id.source_node, id.type_id)] = line;
  }
  std::size_t get(const dc::DroppedTransfer& d) const {
    for (const auto* t : {&dc::kRawCommandType, &dc::kEscStatusType, &dc::kNodeStatusType}) {
      if (t->kind != d.kind) continue;
      const auto it = lines_.find(key(d.source_node, t->id));
      return it == lines_.end() ? 0 : it->second;
    }
    return 0;
  }

 private:
  static std::uint32_t key(std::uint8_t node, std::uint16_t type) {
    return std::uint32_t{node} << 16 | type;
  }
  std::map<std::uint32_t, std::size_t> lines_;
};

// A partial transfer given up on, on its own line like every malformed input: the line of its
// first frame, the reason, what it was, and where (or why) the decoder gave up on it.
void print_dropped(std::size_t line_no, const dc::DroppedTransfer& d, const StartLines& starts) {
  std::printf("line %zu: malformed: %s: node %u tid %u %s, %u frame%s", starts.get(d),
              dc::to_string(d.reason), d.source_node, d.transfer_id, kind_name(d.kind), d.frames,
              d.frames == 1 ? "" : "s");
  switch (d.reason) {
    case dc::DecodeError::kInterrupted:
      std::printf(", a new transfer started at line %zu\n", line_no);
      break;
    case dc::DecodeError::kTransferTimeout:
      std::printf(", no end of transfer within the transfer timeout (line %zu)\n", line_no);
      break;
    default:
      std::printf(", no end of transfer before the end of the input\n");
      break;
  }
}

int decode_stdin() {
  dc::Decoder decoder;
  std::string line;
  std::size_t line_no = 0;
  ParsedLine p;
  dc::Transfer t;
  StartLines starts;
  while (std::getline(std::cin, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (const auto err = parse_line(line, p)) {
      std::printf("line %zu: unparsed: %s\n", line_no, err->c_str());
      continue;
    }
    if (!p.extended) {
      std::printf("line %zu: ignored: standard-id frame (DroneCAN uses 29-bit ids)\n", line_no);
      continue;
    }
    // candump -L lines carry the receive time: a transfer left open longer than the timeout is
    // reported when the log has moved past it (cansend lines have no time: only at the end).
    if (p.t_ns != 0) {
      decoder.expire(p.t_ns,
                     [&](const dc::DroppedTransfer& d) { print_dropped(line_no, d, starts); });
    }
    const dc::FeedResult r = decoder.feed(p.frame, p.t_ns, t);
    if (r.dropped.reason != dc::DecodeError::kNone) print_dropped(line_no, r.dropped, starts);
    if (r.outcome == dc::FeedResult::kComplete) {
      print_transfer(t);
    } else if (r.outcome == dc::FeedResult::kMalformed) {
      std::printf("line %zu: malformed: %s\n", line_no, dc::to_string(r.error));
    } else if (p.frame.len > 0 && dc::parse_tail(p.frame.data[p.frame.len - 1]).start) {
      starts.set(p.frame, line_no);
    }
  }
  decoder.flush([&](const dc::DroppedTransfer& d) { print_dropped(line_no, d, starts); });
  const auto& c = decoder.counters();
  std::fprintf(
      stderr,
      "frames %llu transfers %llu malformed %llu (unknown type %llu, missing start %llu, "
      "bad toggle %llu, bad crc %llu, wrong length %llu, timed out %llu, interrupted %llu, "
      "incomplete %llu)\n",
      static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.transfers),
      static_cast<unsigned long long>(c.malformed()),
      static_cast<unsigned long long>(c.unknown_type),
      static_cast<unsigned long long>(c.missing_start),
      static_cast<unsigned long long>(c.bad_toggle), static_cast<unsigned long long>(c.bad_crc),
      static_cast<unsigned long long>(c.wrong_length),
      static_cast<unsigned long long>(c.transfer_timeout),
      static_cast<unsigned long long>(c.interrupted),
      static_cast<unsigned long long>(c.incomplete));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pendant-can: DroneCAN (UAVCAN v0) encode/decode for bus debugging"};
  app.require_subcommand(1);
  auto* encode = app.add_subcommand("encode", "print the frames of a message in cansend format");
  encode->require_subcommand(1);

  int node = 10, priority = 16, tid = 0;
  auto add_header = [&](CLI::App* sub) {
    sub->add_option("--node", node, "source node id")->check(CLI::Range(1, 127));
    sub->add_option("--priority", priority, "0 (highest) .. 31")->check(CLI::Range(0, 31));
    sub->add_option("--transfer-id", tid, "0..31")->check(CLI::Range(0, 31));
  };

  auto* raw = encode->add_subcommand("rawcommand", "uavcan.equipment.esc.RawCommand");
  add_header(raw);
  std::string values;
  raw->add_option("values", values, "comma-separated int14 commands, e.g. 0,1000,8191,-8192")
      ->required();

  auto* status = encode->add_subcommand("status", "uavcan.equipment.esc.Status");
  add_header(status);
  dc::EscStatus st;
  double voltage = 0, current = 0, temperature = 0;
  int rpm = 0, power = 0, index = 0;
  std::uint32_t errors = 0;
  status->add_option("--error-count", errors, "uint32");
  status->add_option("--voltage", voltage, "V");
  status->add_option("--current", current, "A");
  status->add_option("--temperature", temperature, "K");
  status->add_option("--rpm", rpm, "int18")->check(CLI::Range(-131072, 131071));
  status->add_option("--power-rating-pct", power, "0..127")->check(CLI::Range(0, 127));
  status->add_option("--esc-index", index, "0..31")->check(CLI::Range(0, 31));

  auto* nodestatus = encode->add_subcommand("nodestatus", "uavcan.protocol.NodeStatus");
  add_header(nodestatus);
  std::uint32_t uptime = 0;
  int health = 0, mode = 0;
  nodestatus->add_option("--uptime", uptime, "s");
  nodestatus->add_option("--health", health, "0..3")->check(CLI::Range(0, 3));
  nodestatus->add_option("--mode", mode, "0..7")->check(CLI::Range(0, 7));

  auto* decode = app.add_subcommand("decode", "decode candump -L or cansend lines from stdin");

  CLI11_PARSE(app, argc, argv);
  const dc::TransferHeader header{static_cast<std::uint8_t>(priority),
                                  static_cast<std::uint8_t>(node), static_cast<std::uint8_t>(tid)};
  dc::FrameBatch batch;
  if (*raw) {
    dc::RawCommand cmd;
    std::stringstream ss(values);
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (cmd.count == dc::kMaxRawCommands) {
        std::cerr << "pendant-can: values: '" << values << "': more than 20 commands\n";
        return 2;
      }
      try {
        std::size_t used = 0;
        const long v = std::stol(item, &used);
        if (used != item.size() || v < dc::kRawCommandMin || v > dc::kRawCommandMax)
          throw std::out_of_range(item);
        cmd.cmd[cmd.count++] = static_cast<std::int16_t>(v);
      } catch (const std::exception&) {
        std::cerr << "pendant-can: values: '" << item << "': not an int14 (-8192..8191)\n";
        return 2;
      }
    }
    if (!dc::encode(cmd, header, batch)) return 2;
  } else if (*status) {
    st.error_count = errors;
    st.voltage_v = static_cast<float>(voltage);
    st.current_a = static_cast<float>(current);
    st.temperature_k = static_cast<float>(temperature);
    st.rpm = rpm;
    st.power_rating_pct = static_cast<std::uint8_t>(power);
    st.esc_index = static_cast<std::uint8_t>(index);
    if (!dc::encode(st, header, batch)) return 2;
  } else if (*nodestatus) {
    dc::NodeStatus ns;
    ns.uptime_sec = uptime;
    ns.health = static_cast<std::uint8_t>(health);
    ns.mode = static_cast<std::uint8_t>(mode);
    if (!dc::encode(ns, header, batch)) return 2;
  } else if (*decode) {
    return decode_stdin();
  }
  print_frames(batch);
  return 0;
}
