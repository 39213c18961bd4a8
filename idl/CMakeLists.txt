# idl: every message the stack exchanges (pendant::wire in IDL, pendant::msg in C++).
# At build time, from the same files:
#   - idlc (Cyclone DDS, C)          -> build/idl/cyclone_gen    (default extensibility final)
#   - fastddsgen (Fast DDS, C++)     -> build/idl/fastdds_gen    (never -typeobject: docs/dds-interop.md)
#   - gen/pendant_idlgen.py          -> build/idl/neutral        (neutral structs, diff, random_fill,
#                                                                 converters, Traits<T>)
# Nothing generated is committed. Generated code is compiled without pendant::warnings.
cmake_policy(SET CMP0118 NEW)
find_package(CycloneDDS REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(PENDANT_IDLC idlc REQUIRED)
find_program(PENDANT_FASTDDSGEN fastddsgen REQUIRED)
find_program(PENDANT_GEN_PYTHON NAMES python3 REQUIRED)

# Dependency order: a file's includes come before it. px4/: PX4's px4_msgs types (module
# px4_msgs::msg::dds_, the names the Micro XRCE-DDS Agent puts on the wire; px4/README.md).
set(PENDANT_IDL_FILES header sensors measurement estimate control actuation commands diagnostics
    sim px4/px4_msgs)
set(PENDANT_IDL_STEMS "")
set(idl_files "")
foreach(file IN LISTS PENDANT_IDL_FILES)
  get_filename_component(stem ${file} NAME)
  list(APPEND PENDANT_IDL_STEMS ${stem})
  list(APPEND idl_files ${CMAKE_CURRENT_SOURCE_DIR}/${file}.idl)
  set(idl_path_${stem} ${CMAKE_CURRENT_SOURCE_DIR}/${file}.idl)
endforeach()

set(cy_dir ${CMAKE_CURRENT_BINARY_DIR}/cyclone_gen)
set(fd_dir ${CMAKE_CURRENT_BINARY_DIR}/fastdds_gen)
set(nt_dir ${CMAKE_CURRENT_BINARY_DIR}/neutral)
set(cy_out "")
set(fd_out "")
set(nt_out "")
set(cy_conv "")
set(fd_conv "")
foreach(stem IN LISTS PENDANT_IDL_STEMS)
  list(APPEND cy_out ${cy_dir}/${stem}.c ${cy_dir}/${stem}.h)
  list(APPEND fd_out ${fd_dir}/${stem}.cxx ${fd_dir}/${stem}.h ${fd_dir}/${stem}PubSubTypes.cxx
       ${fd_dir}/${stem}PubSubTypes.h)
  list(APPEND nt_out ${nt_dir}/include/pendant/msg/${stem}.hpp ${nt_dir}/${stem}_support.cpp
       ${nt_dir}/${stem}_ops.cpp)
  list(APPEND cy_conv ${nt_dir}/cyclone/${stem}_cyclone.cpp)
  list(APPEND fd_conv ${nt_dir}/fastdds/${stem}_fastdds.cpp)
endforeach()

# idlc: one file per call (it writes <stem>.c/.h for the file given).
foreach(stem IN LISTS PENDANT_IDL_STEMS)
  add_custom_command(
    OUTPUT ${cy_dir}/${stem}.c ${cy_dir}/${stem}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cy_dir}
    COMMAND ${PENDANT_IDLC} -x final -I ${CMAKE_CURRENT_SOURCE_DIR} -o ${cy_dir}
            ${idl_path_${stem}}
    DEPENDS ${idl_files}
    COMMENT "idlc ${stem}.idl"
    VERBATIM)
endforeach()

# fastddsgen: all files in one call (it also writes included files; one call writes each once).
add_custom_command(
  OUTPUT ${fd_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${fd_dir}
  COMMAND ${PENDANT_FASTDDSGEN} -replace -I ${CMAKE_CURRENT_SOURCE_DIR} -d ${fd_dir} ${idl_files}
  DEPENDS ${idl_files}
  COMMENT "fastddsgen idl/*.idl idl/px4/*.idl"
  VERBATIM)

add_custom_command(
  OUTPUT ${nt_out} ${cy_conv} ${fd_conv} ${nt_dir}/include/pendant/msg/all.hpp
         ${nt_dir}/include/pendant/msg/px4_topics.hpp
  COMMAND ${PENDANT_GEN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/gen/pendant_idlgen.py --out ${nt_dir}
          ${idl_files}
  DEPENDS ${idl_files} ${CMAKE_CURRENT_SOURCE_DIR}/gen/pendant_idlgen.py
  COMMENT "pendant_idlgen idl/*.idl"
  VERBATIM)

# Vendor type support + converters. Each vendor's generated headers share names (<stem>.h), so each
# vendor gets its own object library with only its own folder on the include path.
add_library(pendant_msg_cyclone OBJECT ${cy_out} ${cy_conv})
target_include_directories(pendant_msg_cyclone PRIVATE ${cy_dir} ${nt_dir}/cyclone
                           ${nt_dir}/include ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pendant_msg_cyclone PRIVATE CycloneDDS::ddsc)

add_library(pendant_msg_fastdds OBJECT ${fd_out} ${fd_conv})
target_include_directories(pendant_msg_fastdds PRIVATE ${fd_dir} ${nt_dir}/fastdds
                           ${nt_dir}/include ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pendant_msg_fastdds PRIVATE fastrtps fastcdr)

# pendant::msg: neutral message types (pendant/msg/<stem>.hpp, pendant/msg/all.hpp) with both
# vendors' type support linked in.
add_library(pendant_msg STATIC ${nt_out} $<TARGET_OBJECTS:pendant_msg_cyclone>
            $<TARGET_OBJECTS:pendant_msg_fastdds>)
add_library(pendant::msg ALIAS pendant_msg)
target_include_directories(pendant_msg PUBLIC ${nt_dir}/include ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pendant_msg PUBLIC CycloneDDS::ddsc fastrtps fastcdr)

pendant_add_gtest(NAME px4_msgs_wire_test SOURCES test/px4_msgs_wire_test.cpp
                  test/px4_msgs_wire_cyclone.cpp LINK pendant::msg
                  LABELS unit)
pendant_add_gtest(NAME msg_generated_test SOURCES test/msg_generated_test.cpp test/wire_bytes_test.cpp
                  test/wire_bytes_cyclone.cpp LINK pendant::msg pendant::allocation_guard
                  LABELS unit)
