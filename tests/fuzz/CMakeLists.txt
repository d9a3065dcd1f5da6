# libFuzzer targets for the text readers (sweep files, manifests, text beds). A project of its
# own, not part of the main build: libFuzzer needs clang while rodperc builds with g++, and every
# source here is compiled with coverage instrumentation and sanitizers. scripts/fuzz.sh
# configures it with CXX=clang++-14; the CTest tests fuzz_* of the main build call that script.
cmake_minimum_required(VERSION 3.22)
project(rodperc_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with CXX=clang++-14 (scripts/fuzz.sh does)")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# -O1: fast enough to fuzz, quick to compile (CI has 2 cores); line tables only: stacks name
# files and lines, without the cost of full debug information.
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only")

find_package(nlohmann_json 3.10 REQUIRED)
get_filename_component(RODPERC_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

# The manifest reader stores the code version; a fixed one is enough here.
set(RODPERC_VERSION_STRING "fuzz")
configure_file(${RODPERC_ROOT}/src/core/version.hpp.in
               ${CMAKE_BINARY_DIR}/generated/core/version.hpp @ONLY)

# UBSan must abort (not print and go on) so that libFuzzer records the input; the library gets
# the coverage instrumentation, each target the fuzzer's main at link time.
set(RODPERC_SANITIZE address,undefined)
# libstdc++'s assertions and vector annotations make an index past a vector's size (but inside
# its capacity, where ASan alone sees valid memory) a finding too.
set(RODPERC_SAN_FLAGS -fsanitize=${RODPERC_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -D_GLIBCXX_ASSERTIONS -D_GLIBCXX_SANITIZE_VECTOR)

# Only what the three readers need: sweep (and its task table, which manifests re-derive),
# the bed text format, and the core, geometry and bed sources they call.
add_library(rodperc_fuzz_readers STATIC
  ${RODPERC_ROOT}/src/core/units.cpp
  ${RODPERC_ROOT}/src/core/parameter_table.cpp
  ${RODPERC_ROOT}/src/core/material_parameters.cpp
  ${RODPERC_ROOT}/src/bed/bed_parameters.cpp
  ${RODPERC_ROOT}/src/dem/run_parameters.cpp
  ${RODPERC_ROOT}/src/core/output_file.cpp
  ${RODPERC_ROOT}/src/bed/bed_check.cpp
  ${RODPERC_ROOT}/src/geometry/rod_geometry.cpp
  ${RODPERC_ROOT}/src/bed/bed.cpp
  ${RODPERC_ROOT}/src/bed/bed_protocol.cpp
  ${RODPERC_ROOT}/src/bed/bed_text_io.cpp
  ${RODPERC_ROOT}/src/sweep/grid_axis.cpp
  ${RODPERC_ROOT}/src/sweep/json_reader.cpp
  ${RODPERC_ROOT}/src/sweep/sweep_spec.cpp
  ${RODPERC_ROOT}/src/sweep/task_table.cpp
  ${RODPERC_ROOT}/src/sweep/manifest.cpp)
target_include_directories(rodperc_fuzz_readers PUBLIC ${RODPERC_ROOT}/src
                                                       ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rodperc_fuzz_readers PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(rodperc_fuzz_readers PUBLIC ${RODPERC_SAN_FLAGS}
                                            PRIVATE -fsanitize=fuzzer-no-link -Wall -Wextra)

foreach(target sweep_reader manifest_reader bed_text_reader)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE rodperc_fuzz_readers)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer -Wall -Wextra)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,${RODPERC_SANITIZE})
endforeach()
