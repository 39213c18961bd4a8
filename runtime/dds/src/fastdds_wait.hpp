// Fast DDS helpers the typed backend (fastdds_backend.cpp) and the raw readers (raw_fastdds.cpp)
// share: a timeout as Fast DDS's Duration_t, and one wait on a Fast DDS wait set as a WaitResult.
#pragma once

#include <fastdds/dds/core/condition/WaitSet.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>

#include "pendant/dds/dds.hpp"

namespace pendant::dds::detail {

/// `timeout` (>= 0) as Fast DDS's seconds + nanoseconds.
inline eprosima::fastrtps::Duration_t to_fastdds_duration(std::chrono::nanoseconds timeout) {
  const auto sec = std::chrono::duration_cast<std::chrono::seconds>(timeout);
  return {static_cast<std::int32_t>(sec.count()),
          static_cast<std::uint32_t>((timeout - sec).count())};
}

/// Waits on `waitset` (its triggered conditions into `active`, reserved by the caller so nothing
/// allocates) for at most `timeout`; kStopped when `stopped` is set before or after the wait.
inline WaitResult wait_on(eprosima::fastdds::dds::WaitSet& waitset,
                          eprosima::fastdds::dds::ConditionSeq& active,
                          std::chrono::nanoseconds timeout,
                          const std::atomic<bool>& stopped) noexcept {
  if (stopped) return WaitResult::kStopped;
  const auto rc = waitset.wait(active, to_fastdds_duration(timeout));
  if (stopped) return WaitResult::kStopped;
  return rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ? WaitResult::kData
                                                                   : WaitResult::kTimeout;
}

}  // namespace pendant::dds::detail
