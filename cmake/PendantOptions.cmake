# Project-wide options and the warning/sanitizer settings every project target links.

option(PENDANT_BUILD_TESTS "Build the test suite" ON)
option(PENDANT_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(PENDANT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(PENDANT_WERROR "Treat warnings as errors on project code" ON)
set(PENDANT_SANITIZE "" CACHE STRING "Sanitizers for the whole build: '', 'address;undefined' or 'thread'")
# Restrict the build to some folders, e.g. -DPENDANT_COMPONENTS="idl;runtime/dds;tests/dds".
# Empty (the default) builds everything. A folder is built when it, or a parent of it, is listed.
set(PENDANT_COMPONENTS "" CACHE STRING "Folders to build (empty = all)")

# pendant::warnings: -Wall -Wextra -Werror (and friends) for code we own. Generated code does not
# link it: we do not control what idlc and fastddsgen emit.
add_library(pendant_warnings INTERFACE)
add_library(pendant::warnings ALIAS pendant_warnings)
target_compile_options(pendant_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wconversion -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  $<$<BOOL:${PENDANT_WERROR}>:-Werror>)

if(PENDANT_SANITIZE)
  string(REPLACE ";" "," _pendant_san "${PENDANT_SANITIZE}")
  add_compile_options(-fsanitize=${_pendant_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_pendant_san})
endif()

# True when `dir` (relative to the source root) is selected by PENDANT_COMPONENTS.
function(pendant_component_selected dir out)
  if(NOT PENDANT_COMPONENTS)
    set(${out} TRUE PARENT_SCOPE)
    return()
  endif()
  foreach(c IN LISTS PENDANT_COMPONENTS)
    # selected if dir is c or below c, or dir is a parent of c (so the parent's CMakeLists runs)
    string(FIND "${dir}/" "${c}/" pos_below)
    string(FIND "${c}/" "${dir}/" pos_above)
    if(pos_below EQUAL 0 OR pos_above EQUAL 0)
      set(${out} TRUE PARENT_SCOPE)
      return()
    endif()
  endforeach()
  set(${out} FALSE PARENT_SCOPE)
endfunction()

# Adds `dir` (relative to the source root) if selected.
function(pendant_add_component dir)
  pendant_component_selected(${dir} selected)
  if(selected)
    add_subdirectory(${CMAKE_SOURCE_DIR}/${dir} ${CMAKE_BINARY_DIR}/${dir})
  endif()
endfunction()

# Adds every child folder of the current source dir that has a CMakeLists.txt. Call it from a
# top-level folder's CMakeLists.txt.
function(pendant_add_children)
  file(GLOB children RELATIVE ${CMAKE_SOURCE_DIR} LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY ${CMAKE_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_SOURCE_DIR}/${child}/CMakeLists.txt)
      pendant_add_component(${child})
    endif()
  endforeach()
endfunction()
