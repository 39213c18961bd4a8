// Cyclone DDS half of pendant::dds::RawReaders: dds_takecdr hands out the received serdata, whose
// serialized form (ddsi_serdata_to_ser) is the CDR as it arrived, encapsulation header first.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include "cyclone_qos.hpp"
#include "raw_backend.hpp"

namespace pendant::dds::detail {
namespace {

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("Cyclone DDS: " + what + ": " + dds_strretcode(rc));
}

class CycloneRaw final : public RawReadersBackend {
 public:
  CycloneRaw(std::shared_ptr<ParticipantBackend> owner, const std::filesystem::path& qos_dir)
      : owner_(std::move(owner)),
        participant_(*static_cast<const dds_entity_t*>(owner_->native_participant())),
        profiles_(QosProfiles::load(qos_dir / kCycloneProfiles, /*strict=*/true)) {
    waitset_ = dds_create_waitset(participant_);
    if (waitset_ < 0) fail("creating a wait set", waitset_);
    guard_ = dds_create_guardcondition(participant_);
    if (guard_ < 0) fail("creating a guard condition", guard_);
    dds_waitset_attach(waitset_, guard_, guard_);
  }
  ~CycloneRaw() override {
    for (const auto& r : readers_) dds_delete(r);
    dds_delete(waitset_);
    dds_delete(guard_);
  }

  std::size_t add(const msg::TypeOps& ops, std::string_view topic, std::string_view profile,
                  std::int32_t min_depth) override {
    QosProfile p = profiles_.reader(profile);
    if (p.history == QosProfile::History::kKeepLast) p.depth = std::max(p.depth, min_depth);
    const std::string name(topic);
    const dds_entity_t t = dds_create_topic(
        participant_, static_cast<const dds_topic_descriptor_t*>(ops.cyclone_descriptor),
        name.c_str(), nullptr, nullptr);
    if (t < 0) fail("creating topic " + name, t);
    const CycloneQos qos(p);
    const dds_entity_t r = dds_create_reader(participant_, t, qos.q, nullptr);
    if (r < 0) fail("creating a raw reader on " + name, r);
    const dds_entity_t c = dds_create_readcondition(r, DDS_ANY_STATE);
    if (c < 0) fail("creating a read condition", c);
    const dds_return_t rc = dds_waitset_attach(waitset_, c, c);
    if (rc < 0) fail("attaching a raw reader", rc);
    readers_.push_back(r);
    return readers_.size() - 1;
  }
  std::size_t size() const noexcept override { return readers_.size(); }

  WaitResult wait(std::chrono::nanoseconds timeout) noexcept override {
    if (stopped_) return WaitResult::kStopped;
    dds_attach_t triggered[32];
    const dds_return_t n = dds_waitset_wait(waitset_, triggered, 32, timeout.count());
    if (stopped_) return WaitResult::kStopped;
    return n > 0 ? WaitResult::kData : WaitResult::kTimeout;
  }

  std::size_t take(std::size_t reader, std::span<std::uint8_t> out) noexcept override {
    ddsi_serdata* sd = nullptr;
    dds_sample_info_t info{};
    while (dds_takecdr(readers_[reader], &sd, 1, &info, DDS_ANY_STATE) == 1) {
      if (!info.valid_data) {  // dispose/unregister: no sample
        ddsi_serdata_unref(sd);
        continue;
      }
      const std::uint32_t n = ddsi_serdata_size(sd);
      if (n <= out.size()) ddsi_serdata_to_ser(sd, 0, n, out.data());
      ddsi_serdata_unref(sd);
      return n;
    }
    return 0;
  }

  ReaderStatus status(std::size_t reader) noexcept override {
    ReaderStatus s;
    const dds_entity_t r = readers_[reader];
    dds_subscription_matched_status_t m{};
    if (dds_get_subscription_matched_status(r, &m) >= 0)
      s.matched_writers = static_cast<std::int32_t>(m.current_count);
    dds_sample_lost_status_t lost{};
    if (dds_get_sample_lost_status(r, &lost) >= 0) s.samples_lost = lost.total_count;
    return s;
  }

  void stop() noexcept override {
    stopped_ = true;
    dds_set_guardcondition(guard_, true);
  }

 private:
  std::shared_ptr<ParticipantBackend> owner_;
  dds_entity_t participant_;
  QosProfiles profiles_;
  dds_entity_t waitset_ = 0;
  dds_entity_t guard_ = 0;
  std::vector<dds_entity_t> readers_;
  std::atomic<bool> stopped_{false};
};

}  // namespace

std::unique_ptr<RawReadersBackend> make_cyclone_raw(std::shared_ptr<ParticipantBackend> owner,
                                                    const std::filesystem::path& qos_dir) {
  return std::make_unique<CycloneRaw>(std::move(owner), qos_dir);
}

}  // namespace pendant::dds::detail
