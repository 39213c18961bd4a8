#include "pendant/dds/raw_reader.hpp"

#include "backend.hpp"
#include "raw_backend.hpp"

namespace pendant::dds {

RawReaders::RawReaders(Participant& participant, const std::filesystem::path& qos_dir) {
  const auto dir = qos_dir.empty() ? find_qos_dir() : qos_dir;
  auto owner = participant.backend().shared_from_this();
  impl_ = participant.vendor() == Vendor::kFastDds
              ? detail::make_fastdds_raw(std::move(owner), dir)
              : detail::make_cyclone_raw(std::move(owner), dir);
}
RawReaders::~RawReaders() = default;

std::size_t RawReaders::add(const msg::TypeOps& ops, std::string_view topic,
                            std::string_view profile, std::int32_t min_depth) {
  return impl_->add(ops, topic, profile, min_depth);
}
std::size_t RawReaders::size() const noexcept {
  return impl_->size();
}
WaitResult RawReaders::wait(std::chrono::nanoseconds timeout) noexcept {
  return impl_->wait(timeout);
}
std::size_t RawReaders::take(std::size_t reader, std::span<std::uint8_t> out) noexcept {
  return impl_->take(reader, out);
}
ReaderStatus RawReaders::status(std::size_t reader) noexcept {
  return impl_->status(reader);
}
void RawReaders::stop() noexcept {
  impl_->stop();
}

}  // namespace pendant::dds
