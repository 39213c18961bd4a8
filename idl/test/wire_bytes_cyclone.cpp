// Cyclone's serialiser on its own translation unit: Cyclone's ddsi headers define PID_* macros
// that clash with Fast DDS's headers, which wire_bytes_test.cpp includes.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <vector>

namespace pendant::wire_test {

/// The XCDR1 bytes (native byte order, no encapsulation header) dds_stream_write makes of a
/// Cyclone C sample described by `descriptor` (a dds_topic_descriptor_t).
std::vector<std::uint8_t> cyclone_stream_bytes(const void* sample, const void* descriptor) {
  constexpr std::uint32_t kXcdr1 = 1;  // CDR_ENC_VERSION_1 (dds/ddsi/q_protocol.h)
  const auto* desc = static_cast<const dds_topic_descriptor_t*>(descriptor);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, kXcdr1);
  dds_stream_write(&os, static_cast<const char*>(sample), desc->m_ops);
  std::vector<std::uint8_t> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

}  // namespace pendant::wire_test
