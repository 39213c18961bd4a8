// Cyclone's CDR stream writer, in a translation unit of its own: Cyclone's ddsi headers define
// macros (PID_PAD, ...) that break Fast DDS's headers.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <vector>

namespace px4_wire_test {

std::vector<std::uint8_t> cyclone_serialize(const void* descriptor, const void* sample) {
  const auto* desc = static_cast<const dds_topic_descriptor_t*>(descriptor);
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1 /* XCDR1 */);
  dds_stream_write(&os, static_cast<const char*>(sample), desc->m_ops);
  std::vector<std::uint8_t> out(os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

std::size_t cyclone_sample_size(const void* descriptor) {
  return static_cast<const dds_topic_descriptor_t*>(descriptor)->m_size;
}
std::uint32_t cyclone_nkeys(const void* descriptor) {
  return static_cast<const dds_topic_descriptor_t*>(descriptor)->m_nkeys;
}
const char* cyclone_type_name(const void* descriptor) {
  return static_cast<const dds_topic_descriptor_t*>(descriptor)->m_typename;
}

}  // namespace px4_wire_test
