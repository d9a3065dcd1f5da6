cmake_minimum_required(VERSION 3.22)
project(rodperc VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 without -ffast-math: results must be bit-reproducible and IEEE (NaN checks work).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(RODPERC_NATIVE "Tune for the build machine (-march=native)" OFF)

find_package(MPI REQUIRED COMPONENTS C)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "rodperc needs parallel HDF5 (Debian: libhdf5-openmpi-dev); found a serial build")
endif()
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)

# Code version recorded in every store: git describe when available.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE RODPERC_GIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RODPERC_GIT)
  set(RODPERC_GIT "nogit")
endif()
set(RODPERC_VERSION_STRING "${PROJECT_VERSION}+${RODPERC_GIT}")
configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/core/version.hpp @ONLY)

function(rodperc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion)
  if(RODPERC_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()

# Physics: geometry, bed, DEM. Knows nothing of MPI, HDF5 or JSON.
file(GLOB RODPERC_PHYSICS_SRC CONFIGURE_DEPENDS
  src/core/*.cpp src/geometry/*.cpp src/bed/*.cpp src/dem/*.cpp)
add_library(rodperc_physics STATIC ${RODPERC_PHYSICS_SRC})
target_include_directories(rodperc_physics PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(rodperc_physics PUBLIC Eigen3::Eigen)
rodperc_warnings(rodperc_physics)

# Derived results (fits). Physics result types + Eigen only.
file(GLOB RODPERC_INDEX_SRC CONFIGURE_DEPENDS src/index/*.cpp)
add_library(rodperc_index STATIC ${RODPERC_INDEX_SRC})
target_link_libraries(rodperc_index PUBLIC rodperc_physics)
rodperc_warnings(rodperc_index)

# Sweep files, task table, manifests.
file(GLOB RODPERC_SWEEP_SRC CONFIGURE_DEPENDS src/sweep/*.cpp)
add_library(rodperc_sweep STATIC ${RODPERC_SWEEP_SRC})
target_link_libraries(rodperc_sweep PUBLIC rodperc_physics nlohmann_json::nlohmann_json)
rodperc_warnings(rodperc_sweep)

# HDF5 store (parallel through MPI-IO).
file(GLOB RODPERC_STORE_SRC CONFIGURE_DEPENDS src/store/*.cpp)
add_library(rodperc_store STATIC ${RODPERC_STORE_SRC})
target_include_directories(rodperc_store PUBLIC ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(rodperc_store PUBLIC ${HDF5_C_DEFINITIONS} H5_USE_110_API)
target_link_libraries(rodperc_store PUBLIC rodperc_physics rodperc_index rodperc_sweep
  ${HDF5_C_LIBRARIES} MPI::MPI_C nlohmann_json::nlohmann_json)
rodperc_warnings(rodperc_store)

# Master/worker campaigns.
file(GLOB RODPERC_CAMPAIGN_SRC CONFIGURE_DEPENDS src/campaign/*.cpp)
if(RODPERC_CAMPAIGN_SRC)
  add_library(rodperc_campaign STATIC ${RODPERC_CAMPAIGN_SRC})
  target_link_libraries(rodperc_campaign PUBLIC rodperc_store rodperc_sweep MPI::MPI_C)
  rodperc_warnings(rodperc_campaign)
endif()

file(GLOB RODPERC_CLI_SRC CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(rodperc ${RODPERC_CLI_SRC})
target_link_libraries(rodperc PRIVATE rodperc_store rodperc_sweep rodperc_index
  $<$<TARGET_EXISTS:rodperc_campaign>:rodperc_campaign> nlohmann_json::nlohmann_json)
rodperc_warnings(rodperc)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
