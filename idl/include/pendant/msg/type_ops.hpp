// Binding between a vendor-neutral message type (pendant::msg::X, generated from idl/*.idl) and the
// two vendors' generated type support. The generator (idl/gen/pendant_idlgen.py) specializes
// pendant::msg::Traits<X> for every struct with a `// @topic:` line; runtime/dds uses it, so adding
// a message or a field never needs hand-written glue.
#pragma once

#include <concepts>
#include <cstddef>
#include <string_view>

namespace pendant::msg {

/// Type-erased conversion functions for one message type. All pointers are to fully constructed
/// objects; conversions copy fixed-size data only (no allocation).
struct TypeOps {
  std::string_view type_name;  ///< scoped IDL name both vendors put on the wire, "pendant::wire::X"
  std::size_t neutral_size;    ///< sizeof(pendant::msg::X)

  // Cyclone DDS (C): the idlc descriptor and the neutral <-> C struct copies.
  const void* cyclone_descriptor;  ///< const dds_topic_descriptor_t*
  void (*to_cyclone)(const void* neutral, void* cyclone) noexcept;
  void (*from_cyclone)(const void* cyclone, void* neutral) noexcept;

  // Fast DDS (C++): a new TopicDataType (eprosima::fastdds::dds::TopicDataType*, the caller owns
  // it, normally by handing it to a TypeSupport) and the neutral <-> generated class copies.
  // Samples are created with TopicDataType::createData().
  void* (*new_fastdds_type)();
  void (*to_fastdds)(const void* neutral, void* fastdds) noexcept;
  void (*from_fastdds)(const void* fastdds, void* neutral) noexcept;
};

/// Specialized by the generated code for every topic type:
///   static constexpr std::string_view kTopicName;  // default DDS topic name ("pendant/...")
///   static const TypeOps& ops();
template <typename T>
struct Traits;

/// True for the generated topic types.
template <typename T>
concept TopicType = requires {
  { Traits<T>::kTopicName } -> std::convertible_to<std::string_view>;
  { Traits<T>::ops() } -> std::same_as<const TypeOps&>;
};

}  // namespace pendant::msg
