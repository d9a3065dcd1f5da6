include(GoogleTest)

# Every tests/test_*.cpp is one GoogleTest executable linked against the whole library stack.
# Tests find the CLI binary, the source tree and the Debian python through these definitions.
file(GLOB RODPERC_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${RODPERC_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # test_physics_* and test_bed_* see only the physics library (it must not need MPI/HDF5/JSON);
  # test_pores_geometry* and test_pores_network* the pore library; test_sweep_* the sweep
  # library; the rest the whole stack.
  if(name MATCHES "^test_(physics|bed|dem)_")
    target_link_libraries(${name} PRIVATE rodperc_physics GTest::gtest GTest::gtest_main)
  elseif(name MATCHES "^test_pores_geometry|^test_pores_network")
    target_link_libraries(${name} PRIVATE rodperc_pores GTest::gtest GTest::gtest_main)
  elseif(name MATCHES "^test_sweep_")
    target_link_libraries(${name} PRIVATE rodperc_sweep GTest::gtest GTest::gtest_main)
  else()
    target_link_libraries(${name} PRIVATE rodperc_store rodperc_sweep rodperc_index
      rodperc_campaign GTest::gtest GTest::gtest_main)
  endif()
  target_compile_definitions(${name} PRIVATE RODPERC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(TARGET rodperc AND NOT name MATCHES "^test_(physics|bed|dem|sweep)_|^test_pores_geometry|^test_pores_network")
    target_compile_definitions(${name} PRIVATE RODPERC_BIN="$<TARGET_FILE:rodperc>")
    add_dependencies(${name} rodperc)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# MPI tests (Cabana-style): one executable with an MPI-aware main, registered at 1, 2 and 4
# ranks. --oversubscribe because CI has 2 cores; root needs the two OMPI_ALLOW variables.
file(GLOB RODPERC_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_*.cpp)
if(RODPERC_MPI_TESTS)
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

# Python analysis tests run with Debian's interpreter.
file(GLOB RODPERC_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/py/test_*.py)
foreach(py ${RODPERC_PY_TESTS})
  get_filename_component(name ${py} NAME_WE)
  add_test(NAME py_${name} COMMAND /usr/bin/python3 ${py})
  set_tests_properties(py_${name} PROPERTIES TIMEOUT 600
    ENVIRONMENT "RODPERC_BIN=$<TARGET_FILE:rodperc>;RODPERC_SOURCE_DIR=${CMAKE_SOURCE_DIR};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()
