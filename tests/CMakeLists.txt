include(GoogleTest)

# Every tests/test_*.cpp is one GoogleTest executable, linked against the libraries its name
# says it may use (so a test of the physics cannot reach the store by accident). Tests find the
# CLI binary, the source tree and the Debian python through these definitions. A test whose
# libraries are not built (RODPERC_PHYSICS_ONLY) is skipped.
file(GLOB RODPERC_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${RODPERC_TESTS})
  get_filename_component(name ${src} NAME_WE)
  # test_physics_*, test_bed_* and test_dem_* see only the physics library (it must not need
  # MPI/HDF5/JSON); test_pores_geometry* and test_pores_network* the pore library; test_index_*
  # the index library (but test_index_cli: the /index group of a store and `rodperc index`);
  # test_sweep_* the sweep library; the rest the whole stack and the CLI binary.
  set(whole_stack OFF)
  if(name MATCHES "^test_(physics|bed|dem)_")
    set(libs rodperc_physics)
  elseif(name MATCHES "^test_pores_geometry|^test_pores_network")
    set(libs rodperc_pores)
  elseif(name MATCHES "^test_index_" AND NOT name STREQUAL "test_index_cli")
    set(libs rodperc_index)
  elseif(name MATCHES "^test_sweep_")
    set(libs rodperc_sweep)
  else()
    set(libs rodperc_store rodperc_sweep rodperc_index rodperc_campaign)
    set(whole_stack ON)
  endif()
  set(missing OFF)
  foreach(lib ${libs})
    if(NOT TARGET ${lib})
      set(missing ON)
    endif()
  endforeach()
  if(missing)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${libs} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE RODPERC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(TARGET rodperc AND whole_stack)
    target_compile_definitions(${name} PRIVATE RODPERC_BIN="$<TARGET_FILE:rodperc>")
    add_dependencies(${name} rodperc)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# MPI tests (Cabana-style): one executable with an MPI-aware main, registered at 1, 2 and 4
# ranks. --oversubscribe because CI has 2 cores; root needs the two OMPI_ALLOW variables.
file(GLOB RODPERC_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cpp)
if(RODPERC_MPI_TESTS AND TARGET rodperc)
  add_executable(test_mpi ${RODPERC_MPI_TESTS} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_main.cpp)
  target_link_libraries(test_mpi PRIVATE rodperc_store rodperc_sweep
    rodperc_campaign GTest::gtest MPI::MPI_C)
  target_compile_definitions(test_mpi PRIVATE RODPERC_BIN="$<TARGET_FILE:rodperc>"
    RODPERC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  foreach(np 1 2 4)
    add_test(NAME mpi_np${np} COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${np}
      $<TARGET_FILE:test_mpi>)
    set_tests_properties(mpi_np${np} PROPERTIES TIMEOUT 600
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  endforeach()
endif()

# Python analysis tests run with Debian's interpreter (they drive the CLI binary).
file(GLOB RODPERC_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/py/test_*.py)
if(NOT TARGET rodperc)
  set(RODPERC_PY_TESTS "")
endif()
foreach(py ${RODPERC_PY_TESTS})
  get_filename_component(name ${py} NAME_WE)
  add_test(NAME py_${name} COMMAND /usr/bin/python3 ${py})
  set_tests_properties(py_${name} PROPERTIES TIMEOUT 600
    ENVIRONMENT "RODPERC_BIN=$<TARGET_FILE:rodperc>;RODPERC_SOURCE_DIR=${CMAKE_SOURCE_DIR};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()

# Fuzzing of the text readers (tests/fuzz, libFuzzer): built by scripts/fuzz.sh with clang, in a
# project of its own under this build folder, then each target fuzzed for a bounded time over a
# temporary copy of its seeds. Registered whatever the machine has: scripts/setup.sh installs
# clang and libFuzzer, so a machine without them fails fuzz_build rather than skipping it.
if(TARGET rodperc_sweep)
  set(RODPERC_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz_* test fuzzes its reader")
  set(fuzz_env "RODPERC_FUZZ_BUILD=${CMAKE_BINARY_DIR}/fuzz")
  add_test(NAME fuzz_build COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh --build)
  # A high cost starts the build (a minute of 2 cores) and then the fuzzing among the first tests
  # of a parallel run, beside the long ones, rather than after everything else.
  set_tests_properties(fuzz_build PROPERTIES TIMEOUT 600 ENVIRONMENT "${fuzz_env}"
    FIXTURES_SETUP rodperc_fuzzers COST 1000)
  foreach(target sweep_reader manifest_reader bed_text_reader)
    add_test(NAME fuzz_${target}
      COMMAND ${CMAKE_SOURCE_DIR}/scripts/fuzz.sh --target ${target} ${RODPERC_FUZZ_SECONDS})
    set_tests_properties(fuzz_${target} PROPERTIES TIMEOUT 300 ENVIRONMENT "${fuzz_env}"
      FIXTURES_REQUIRED rodperc_fuzzers COST 900)
  endforeach()
endif()

# The C++ sources follow .clang-format: part of the test command (scripts/check_format.sh).
find_program(RODPERC_CLANG_FORMAT clang-format)
if(RODPERC_CLANG_FORMAT)
  add_test(NAME format COMMAND ${CMAKE_SOURCE_DIR}/scripts/check_format.sh)
else()
  message(WARNING "clang-format not found: the format check is not registered (scripts/setup.sh installs it)")
endif()
