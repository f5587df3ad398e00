# Every TEST() becomes its own ctest (gtest_discover_tests), so adding a test needs no CMake edit.
# Labels: unit (kernels), verification (analytical solutions), mpi (rank counts), regression.
set(ARCHDEM_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(kind unit verification regression)
  file(GLOB ${kind}_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*.cpp)
  if(${kind}_SOURCES)
    add_executable(archdem_${kind}_tests ${${kind}_SOURCES})
    target_link_libraries(archdem_${kind}_tests PRIVATE archdem GTest::gtest_main)
    target_include_directories(archdem_${kind}_tests PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
    # Case-file tests corrupt files with the HDF5 C API to check read_case's validation.
    target_link_libraries(archdem_${kind}_tests PRIVATE archdem_hdf5)
    target_compile_definitions(archdem_${kind}_tests PRIVATE
      ARCHDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ARCHDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
    gtest_discover_tests(archdem_${kind}_tests TEST_PREFIX "${kind}." PROPERTIES LABELS ${kind}
                         DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/CMakeLists.txt)
  add_subdirectory(mpi)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/robust/CMakeLists.txt AND NOT ARCHDEM_FUZZ)
  add_subdirectory(robust)
endif()
# The layering (tests/layering/check_layers.py): only src/parallel uses MPI, and every #include of src/
# and include/ is allowed by the layer table of the root CMakeLists.txt, handed over here.
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(layer_table "")
foreach(layer ${ARCHDEM_LAYERS})
  string(REPLACE ";" "," used "${ARCHDEM_LAYER_USES_${layer}}")
  list(APPEND layer_table "${layer}=${used}")
endforeach()
add_test(NAME unit.layering
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.py ${PROJECT_SOURCE_DIR} ${layer_table})
set_tests_properties(unit.layering PROPERTIES LABELS unit)
# The checker itself: each kind of violation, planted in a scratch tree, must be reported.
add_test(NAME unit.layering_finds_violations
         COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/layering/test_check_layers.py)
set_tests_properties(unit.layering_finds_violations PROPERTIES LABELS unit)
