# pendant-record: records every Pendant topic into MCAP (mcap.dev), and pendant::mcap, the pure
# MCAP writer/reader library it writes with (no I/O: bytes into a Sink).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PENDANT_ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_library(pendant_mcap mcap/src/writer.cpp mcap/src/reader.cpp)
add_library(pendant::mcap ALIAS pendant_mcap)
target_include_directories(pendant_mcap PUBLIC mcap/include)
target_link_libraries(pendant_mcap PRIVATE PkgConfig::PENDANT_ZSTD pendant::warnings)

pendant_add_gtest(NAME mcap_writer_test SOURCES mcap/test/mcap_writer_test.cpp
                  LINK pendant::mcap PkgConfig::PENDANT_ZSTD LABELS unit)

# MCAP schemas (omgidl text, includes resolved) generated from idl/ at build time.
file(GLOB rec_idl CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/*.idl)
set(rec_gen ${CMAKE_CURRENT_BINARY_DIR}/gen/record_schemas.hpp)
add_custom_command(
  OUTPUT ${rec_gen}
  COMMAND ${PENDANT_GEN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen/record_schemas.py
          --idlgen ${CMAKE_SOURCE_DIR}/idl/gen/pendant_idlgen.py --out ${rec_gen} ${rec_idl}
  DEPENDS ${rec_idl} ${CMAKE_CURRENT_SOURCE_DIR}/gen/record_schemas.py
          ${CMAKE_SOURCE_DIR}/idl/gen/pendant_idlgen.py
  COMMENT "record_schemas idl/*.idl"
  VERBATIM)

# The recorder without its main: topic table, queue, rotating MCAP files, --info (tests use it).
add_library(pendant_record_core STATIC src/topics.cpp src/recording.cpp src/info.cpp ${rec_gen})
target_include_directories(pendant_record_core PUBLIC src ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(pendant_record_core PUBLIC pendant::mcap pendant::msg
                      PRIVATE nlohmann_json::nlohmann_json pendant::warnings)

add_executable(pendant-record src/main.cpp)
target_link_libraries(pendant-record PRIVATE pendant_record_core pendant::dds CLI11::CLI11
                      nlohmann_json::nlohmann_json Threads::Threads pendant::warnings)
install(TARGETS pendant-record RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
