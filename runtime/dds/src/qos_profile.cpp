// Reader of the Fast-DDS-shaped QoS profile files (see qos_profile.hpp).
#include "pendant/dds/qos_profile.hpp"

#include <tinyxml2.h>

#include <charconv>
#include <stdexcept>

namespace pendant::dds {
namespace {

using tinyxml2::XMLElement;

class Parser {
 public:
  Parser(std::filesystem::path file, bool strict) : file_(std::move(file)), strict_(strict) {}

  [[noreturn]] void fail(const XMLElement* e, std::string_view value,
                         std::string_view reason) const {
    throw std::runtime_error(file_.string() + ":" + std::to_string(e ? e->GetLineNum() : 0) + ": " +
                             (e ? e->Name() : "?") + ": '" + std::string(value) +
                             "': " + std::string(reason));
  }

  std::string text(const XMLElement* e) const {
    const char* t = e->GetText();
    if (!t) fail(e, "", "empty element");
    std::string s(t);
    const auto b = s.find_first_not_of(" \t\r\n");
    const auto en = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? std::string() : s.substr(b, en - b + 1);
  }

  std::int64_t integer(const XMLElement* e) const {
    const std::string s = text(e);
    std::int64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < 0) {
      fail(e, s, "expected a non-negative integer");
    }
    return v;
  }

  void unknown(const XMLElement* e) const {
    if (strict_) fail(e, e->Name(), "element not supported by Pendant's QoS reader; remove it");
  }

  /// <x><sec>S</sec><nanosec>N</nanosec></x>, or DURATION_INFINITY as text.
  std::optional<std::chrono::nanoseconds> duration(const XMLElement* e) const {
    if (e->GetText() && text(e) == "DURATION_INFINITY") return std::nullopt;
    std::int64_t sec = 0;
    std::int64_t nsec = 0;
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string_view n = c->Name();
      if (n == "sec") {
        if (text(c) == "DURATION_INFINITY") return std::nullopt;
        sec = integer(c);
      } else if (n == "nanosec") {
        nsec = integer(c);
        if (nsec >= 1'000'000'000) fail(c, text(c), "nanosec must be below 1e9");
      } else {
        fail(c, n, "expected sec or nanosec");
      }
    }
    return std::chrono::seconds(sec) + std::chrono::nanoseconds(nsec);
  }

  template <typename E>
  E kind(const XMLElement* parent,
         std::initializer_list<std::pair<std::string_view, E>> choices) const {
    const XMLElement* k = parent->FirstChildElement("kind");
    if (!k) fail(parent, "", "missing <kind>");
    const std::string v = text(k);
    std::string list;
    for (const auto& [name, value] : choices) {
      if (v == name) return value;
      list += (list.empty() ? "" : ", ") + std::string(name);
    }
    fail(k, v, "expected one of " + list);
  }

  QosProfile profile(const XMLElement* e) const {
    using P = QosProfile;
    P p;
    const char* name = e->Attribute("profile_name");
    if (!name || !*name) fail(e, "", "missing profile_name attribute");
    p.name = name;
    bool have_history = false;
    bool have_reliability = false;
    bool have_durability = false;
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string_view n = c->Name();
      if (n == "topic") {
        for (auto* t = c->FirstChildElement(); t; t = t->NextSiblingElement()) {
          if (std::string_view(t->Name()) != "historyQos") {
            unknown(t);
            continue;
          }
          have_history = true;
          p.history = kind<P::History>(
              t, {{"KEEP_LAST", P::History::kKeepLast}, {"KEEP_ALL", P::History::kKeepAll}});
          if (const auto* d = t->FirstChildElement("depth")) {
            const auto depth = integer(d);
            if (depth < 1 || depth > 100000) fail(d, text(d), "depth must be in 1..100000");
            p.depth = static_cast<std::int32_t>(depth);
          }
        }
      } else if (n == "qos") {
        for (auto* q = c->FirstChildElement(); q; q = q->NextSiblingElement()) {
          const std::string_view qn = q->Name();
          if (qn == "reliability") {
            have_reliability = true;
            p.reliability = kind<P::Reliability>(q, {{"BEST_EFFORT", P::Reliability::kBestEffort},
                                                     {"RELIABLE", P::Reliability::kReliable}});
            if (const auto* m = q->FirstChildElement("max_blocking_time")) {
              const auto d = duration(m);
              if (!d) fail(m, "DURATION_INFINITY", "a finite max_blocking_time is required");
              p.max_blocking_time = *d;
            }
          } else if (qn == "durability") {
            have_durability = true;
            p.durability =
                kind<P::Durability>(q, {{"VOLATILE", P::Durability::kVolatile},
                                        {"TRANSIENT_LOCAL", P::Durability::kTransientLocal}});
          } else if (qn == "deadline") {
            const auto* period = q->FirstChildElement("period");
            if (!period) fail(q, "", "missing <period>");
            p.deadline = duration(period);
          } else if (qn == "liveliness") {
            p.liveliness = kind<P::Liveliness>(
                q, {{"AUTOMATIC", P::Liveliness::kAutomatic},
                    {"MANUAL_BY_PARTICIPANT", P::Liveliness::kManualByParticipant},
                    {"MANUAL_BY_TOPIC", P::Liveliness::kManualByTopic}});
            if (const auto* l = q->FirstChildElement("lease_duration"))
              p.lease_duration = duration(l);
            if (const auto* a = q->FirstChildElement("announcement_period")) {
              p.announcement_period = duration(a);
            }
          } else if (qn == "ownership") {
            p.ownership = kind<P::Ownership>(
                q, {{"SHARED", P::Ownership::kShared}, {"EXCLUSIVE", P::Ownership::kExclusive}});
          } else {
            unknown(q);
          }
        }
      } else {
        unknown(c);
      }
    }
    // Vendor defaults differ (e.g. writer vs reader reliability): say everything that matters.
    if (!have_history) fail(e, p.name, "profile must set <topic><historyQos>");
    if (!have_reliability) fail(e, p.name, "profile must set <qos><reliability>");
    if (!have_durability) fail(e, p.name, "profile must set <qos><durability>");
    return p;
  }

  QosProfiles load() const {
    tinyxml2::XMLDocument doc;
    if (doc.LoadFile(file_.c_str()) != tinyxml2::XML_SUCCESS) {
      throw std::runtime_error(file_.string() +
                               ": cannot read QoS profiles: " + std::string(doc.ErrorStr()) +
                               " (set PENDANT_QOS_DIR to the folder holding the profile files)");
    }
    const XMLElement* root = doc.RootElement();
    if (std::string_view(root->Name()) == "dds") root = root->FirstChildElement("profiles");
    if (!root || std::string_view(root->Name()) != "profiles") {
      fail(doc.RootElement(), doc.RootElement()->Name(), "root element must be <profiles>");
    }
    QosProfiles out;
    out.file = file_;
    for (auto* e = root->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string_view n = e->Name();
      auto* map = n == "data_writer" ? &out.writers : n == "data_reader" ? &out.readers : nullptr;
      if (!map) {
        unknown(e);
        continue;
      }
      QosProfile p = profile(e);
      const std::string name = p.name;
      if (!map->emplace(name, std::move(p)).second) fail(e, name, "duplicate profile_name");
    }
    return out;
  }

 private:
  std::filesystem::path file_;
  bool strict_;
};

const QosProfile& find(const std::map<std::string, QosProfile, std::less<>>& map,
                       std::string_view name, std::string_view kind,
                       const std::filesystem::path& file) {
  const auto it = map.find(name);
  if (it != map.end()) return it->second;
  std::string known;
  for (const auto& [n, p] : map) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown QoS profile '" + std::string(name) + "' for " +
                              std::string(kind) + " in " + file.string() + "; known: " + known +
                              " (add a profile there, or use one of these)");
}

}  // namespace

QosProfiles QosProfiles::load(const std::filesystem::path& file, bool strict) {
  return Parser(file, strict).load();
}

const QosProfile& QosProfiles::writer(std::string_view name) const {
  return find(writers, name, "data_writer", file);
}

const QosProfile& QosProfiles::reader(std::string_view name) const {
  return find(readers, name, "data_reader", file);
}

}  // namespace pendant::dds
