// Internal: the vendor halves of pendant::dds::RawReaders.
#pragma once

#include <filesystem>
#include <memory>

#include "backend.hpp"
#include "pendant/dds/raw_reader.hpp"

namespace pendant::dds::detail {

std::unique_ptr<RawReadersBackend> make_cyclone_raw(std::shared_ptr<ParticipantBackend> owner,
                                                    const std::filesystem::path& qos_dir);
std::unique_ptr<RawReadersBackend> make_fastdds_raw(std::shared_ptr<ParticipantBackend> owner,
                                                    const std::filesystem::path& qos_dir);

}  // namespace pendant::dds::detail
