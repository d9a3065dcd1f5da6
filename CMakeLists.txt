cmake_minimum_required(VERSION 3.22)
project(rodperc VERSION 0.4.0 LANGUAGES C CXX)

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
# As HOOMD and Cabana do: the physics can be built and tested on a machine without MPI, HDF5 or
# JSON. ON builds rodperc_physics, rodperc_index, rodperc_pores (when CGAL is found), the
# benchmarks and the tests that link only those (test_physics_*, test_bed_*, test_dem_*,
# test_index_* but test_index_cli, test_pores_geometry*, test_pores_network*); no store,
# campaign, sweep or CLI, no MPI or Python tests.
option(RODPERC_PHYSICS_ONLY "Only the physics libraries and their tests: no MPI, HDF5 or JSON" OFF)
# BUILD_TESTING: CGAL's CMake files declare it too, default OFF, so a build folder configured
# before rodperc had this option caches OFF ("Build the testing tree.") that nobody chose: such a
# cache is set ON once. -DBUILD_TESTING=OFF on a fresh folder, or on any later configure, holds.
get_property(rodperc_bt_doc CACHE BUILD_TESTING PROPERTY HELPSTRING)
if(DEFINED CACHE{BUILD_TESTING} AND rodperc_bt_doc STREQUAL "Build the testing tree."
   AND NOT DEFINED CACHE{RODPERC_BUILD_TESTING_OWNED})
  set(BUILD_TESTING ON CACHE BOOL "Build the tests (GoogleTest, MPI and Python)" FORCE)
endif()
set(RODPERC_BUILD_TESTING_OWNED ON CACHE INTERNAL "BUILD_TESTING is rodperc's option in this cache")
option(BUILD_TESTING "Build the tests (GoogleTest, MPI and Python)" ON)

if(NOT RODPERC_PHYSICS_ONLY)
  find_package(MPI REQUIRED COMPONENTS C)
  add_compile_definitions(OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)  # C API only: no libmpi_cxx
  set(HDF5_PREFER_PARALLEL TRUE)
  find_package(HDF5 REQUIRED COMPONENTS C)
  if(NOT HDF5_IS_PARALLEL)
    message(FATAL_ERROR "rodperc needs parallel HDF5 (Debian: libhdf5-openmpi-dev); found a serial build")
  endif()
  find_package(nlohmann_json 3.10 REQUIRED)
endif()
find_package(Eigen3 REQUIRED NO_MODULE)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
endif()
find_package(Threads REQUIRED)
# Pore networks (src/pores): CGAL's regular triangulation, header-only (Debian libcgal-dev);
# optional in a physics-only build.
if(RODPERC_PHYSICS_ONLY)
  find_package(CGAL QUIET)
else()
  find_package(CGAL REQUIRED)
endif()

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
# The one rod step (src/dem/rod_step.hpp) per lane type: one rod (rod_step_scalar.cpp) and a
# vector register of rods with xsimd (Debian libxsimd-dev, header-only), one file per
# instruction set, chosen at run time (rod_block.cpp), so the default build runs on any x86-64.
# -ffp-contract=off in every one: no fused multiply-add, every lane rounds as a lone rod does.
# -fno-math-errno: a square root is the one instruction (the same IEEE result), without the
# branch to libm that sets errno for a negative argument (nothing reads errno).
# Its headers only: the exported target also links xtl, which the headers used here do not need.
find_package(xsimd REQUIRED)
get_target_property(RODPERC_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(rodperc_physics PRIVATE ${RODPERC_XSIMD_INCLUDE})
set_source_files_properties(src/dem/rod_step_scalar.cpp src/dem/rod_view.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
set_source_files_properties(src/dem/rod_step_sse2.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
set_source_files_properties(src/dem/rod_step_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-fno-math-errno")
set_source_files_properties(src/dem/rod_step_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-ffp-contract=off;-fno-math-errno;-Wno-maybe-uninitialized;-Wno-uninitialized")

# Pore networks of beds: physics + CGAL, no MPI, HDF5 or JSON. CGAL is linked
# privately: only src/pores/periodic_tetrahedralisation_cgal.cpp includes its headers.
if(TARGET CGAL::CGAL)
  file(GLOB RODPERC_PORES_SRC CONFIGURE_DEPENDS src/pores/*.cpp)
  add_library(rodperc_pores STATIC ${RODPERC_PORES_SRC})
  target_link_libraries(rodperc_pores PUBLIC rodperc_physics PRIVATE CGAL::CGAL)
  rodperc_warnings(rodperc_pores)
else()
  message(STATUS "CGAL not found: no src/pores (rodperc_pores) in this physics-only build")
endif()

# A library of the files of some folders; INTERFACE while a folder is still empty.
function(rodperc_library name)
  cmake_parse_arguments(ARG "" "" "GLOBS;DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${ARG_GLOBS})
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS})
    rodperc_warnings(${name})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

# Derived results (fits). Physics result types + Eigen only.
rodperc_library(rodperc_index GLOBS src/index/*.cpp DEPS rodperc_physics)

if(NOT RODPERC_PHYSICS_ONLY)
  # Sweep files, task table, manifests.
  rodperc_library(rodperc_sweep GLOBS src/sweep/*.cpp DEPS rodperc_physics nlohmann_json::nlohmann_json)

  # HDF5 store (parallel through MPI-IO).
  add_library(rodperc_hdf5 INTERFACE)
  target_include_directories(rodperc_hdf5 INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(rodperc_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
  target_link_libraries(rodperc_hdf5 INTERFACE ${HDF5_C_LIBRARIES} MPI::MPI_C)
  # XXH64 of the completion records: Debian's libxxhash (no CMake config file: header + library).
  find_path(XXHASH_INCLUDE_DIR xxhash.h REQUIRED)
  find_library(XXHASH_LIBRARY xxhash REQUIRED)
  add_library(rodperc_xxhash INTERFACE)
  target_include_directories(rodperc_xxhash INTERFACE ${XXHASH_INCLUDE_DIR})
  target_link_libraries(rodperc_xxhash INTERFACE ${XXHASH_LIBRARY})
  # The store knows task inputs and results (physics; the index's tables are core's plain
  # Table, so not the index library) and the pore types; not sweeps: a task table reaches it
  # as a StoreLayoutSpec.
  rodperc_library(rodperc_store GLOBS src/store/*.cpp
    DEPS rodperc_physics rodperc_pores rodperc_hdf5 rodperc_xxhash)

  # Master/worker campaigns.
  rodperc_library(rodperc_campaign GLOBS src/campaign/*.cpp DEPS rodperc_store rodperc_sweep MPI::MPI_C)

  # One task of a store as VTK files (rodperc export).
  rodperc_library(rodperc_export GLOBS src/export/*.cpp DEPS rodperc_store)

  # What each subcommand does, as one function the CLI calls (run, sweep's input, status, summary,
  # index, plan, bed, pores).
  rodperc_library(rodperc_app GLOBS src/app/*.cpp
    DEPS rodperc_store rodperc_sweep rodperc_index rodperc_campaign rodperc_pores
    nlohmann_json::nlohmann_json)

  file(GLOB RODPERC_CLI_SRC CONFIGURE_DEPENDS src/cli/*.cpp)
  if(RODPERC_CLI_SRC)
    add_executable(rodperc ${RODPERC_CLI_SRC})
    target_link_libraries(rodperc PRIVATE rodperc_store rodperc_sweep rodperc_index
      rodperc_campaign rodperc_pores rodperc_export rodperc_app nlohmann_json::nlohmann_json)
    rodperc_warnings(rodperc)

    # cmake --install: the binary, the Python package (where Debian's python3 finds it), the man
    # pages (help2man, from the same text as --help) and bash completion; cpack -G DEB packs the
    # same tree (tests/py/test_install.py installs it into a scratch root).
    include(GNUInstallDirs)
    install(TARGETS rodperc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set(RODPERC_PYTHON_DIR "lib/python3/dist-packages" CACHE STRING
        "where cmake --install puts the Python package rodperc (relative to the prefix)")
    install(DIRECTORY analysis/rodperc DESTINATION ${RODPERC_PYTHON_DIR}
            FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
    install(FILES scripts/rodperc-completion.bash RENAME rodperc
            DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
    install(FILES LICENSE CITATION.cff README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
    find_program(RODPERC_HELP2MAN help2man)
    if(RODPERC_HELP2MAN)
      add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/man/rodperc.1
        COMMAND ${CMAKE_SOURCE_DIR}/scripts/man_pages.sh $<TARGET_FILE:rodperc> ${CMAKE_BINARY_DIR}/man
        DEPENDS rodperc ${CMAKE_SOURCE_DIR}/scripts/man_pages.sh
        COMMENT "man pages (help2man)")
      add_custom_target(man ALL DEPENDS ${CMAKE_BINARY_DIR}/man/rodperc.1)
      install(DIRECTORY ${CMAKE_BINARY_DIR}/man/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
              FILES_MATCHING PATTERN "*.1")
    else()
      message(WARNING "help2man not found: no man pages (scripts/setup.sh installs it)")
    endif()
    set(CPACK_PACKAGE_NAME rodperc)
    set(CPACK_PACKAGE_CONTACT "the rodperc developers")
    set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
        "rod percolation through static beds of spheres (DEM) on MPI into parallel HDF5")
    set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
    set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
    set(CPACK_DEBIAN_PACKAGE_DEPENDS "openmpi-bin, python3-numpy, python3-h5py")
    set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-pandas, python3-matplotlib, python3-scipy")
    set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
    include(CPack)
  endif()
endif()  # NOT RODPERC_PHYSICS_ONLY

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
