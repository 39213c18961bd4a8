// Internal: the interface each vendor backend implements behind pendant::dds.
#pragma once

#include <memory>
#include <string_view>

#include "pendant/dds/dds.hpp"
#include "pendant/dds/qos_profile.hpp"

namespace pendant::dds::detail {

class WaitSetBackend {
 public:
  virtual ~WaitSetBackend() = default;
  virtual void attach(ReaderBackend& reader) = 0;
  virtual WaitResult wait(std::chrono::nanoseconds timeout) noexcept = 0;
  virtual void stop() noexcept = 0;
  virtual bool stopped() const noexcept = 0;
};

class ParticipantBackend : public std::enable_shared_from_this<ParticipantBackend> {
 public:
  virtual ~ParticipantBackend() = default;
  virtual Vendor vendor() const noexcept = 0;
  virtual std::uint32_t domain() const noexcept = 0;
  virtual std::unique_ptr<WriterBackend> create_writer(const msg::TypeOps& ops,
                                                       std::string_view topic,
                                                       std::string_view profile,
                                                       const WriterOptions& options) = 0;
  virtual std::unique_ptr<ReaderBackend> create_reader(const msg::TypeOps& ops,
                                                       std::string_view topic,
                                                       std::string_view profile) = 0;
  virtual std::unique_ptr<WaitSetBackend> create_waitset() = 0;
  /// The vendor's participant, for raw_*.cpp: a `const dds_entity_t*` (Cyclone) or an
  /// `eprosima::fastdds::dds::DomainParticipant*` (Fast DDS).
  virtual const void* native_participant() const noexcept = 0;
};

std::shared_ptr<ParticipantBackend> make_cyclone_participant(const ParticipantOptions& options,
                                                             const std::filesystem::path& qos_dir);
std::shared_ptr<ParticipantBackend> make_fastdds_participant(const ParticipantOptions& options,
                                                             const std::filesystem::path& qos_dir);

/// Appended to a failed secure participant's error.
inline constexpr const char* kSecurityHint =
    "; with DDS Security on, the vendor rejected the identity, governance or permissions (see its "
    "log above; `deploy/pendant security check DIR` verifies the signatures)";

inline constexpr std::string_view kCycloneProfiles = "cyclonedds_profiles.xml";
inline constexpr std::string_view kCycloneConfig = "cyclonedds.xml";
inline constexpr std::string_view kFastDdsProfiles = "fastdds_profiles.xml";

}  // namespace pendant::dds::detail
