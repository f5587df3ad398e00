# MPI tests: the same small model on 1, 2 and 3 ranks (oversubscribed, root-safe), compared bitwise.
add_executable(archdem_mpi_run mpi_run.cpp)
target_link_libraries(archdem_mpi_run PRIVATE archdem)
target_include_directories(archdem_mpi_run PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})

find_program(H5DIFF h5diff REQUIRED)
set(MPI_TEST_ENV OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_rmaps_base_oversubscribe=1)
set(out ${CMAKE_CURRENT_BINARY_DIR})

foreach(np 1 2 3)
  foreach(part metis blocks)
    set(extra "")
    if(part STREQUAL "blocks" AND NOT np EQUAL 1)
      set(extra --hold-margin 0.2 --expect-rebuild --expect-cross-contact)
    endif()
    add_test(NAME mpi.run_${part}_np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} -n ${np} --oversubscribe $<TARGET_FILE:archdem_mpi_run>
                     ${out}/run_${part}_np${np}.h5 --partition ${part} ${extra})
    set_tests_properties(mpi.run_${part}_np${np} PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}"
                         FIXTURES_SETUP mpi_${part}_np${np} TIMEOUT 300 PROCESSORS ${np})
  endforeach()
endforeach()

# Bitwise: histories and fields of every run equal those of the one-rank run (h5diff with no tolerance).
foreach(np 2 3)
  foreach(part metis blocks)
    add_test(NAME mpi.bitwise_${part}_np${np}_vs_np1
             COMMAND ${H5DIFF} ${out}/run_metis_np1.h5 ${out}/run_${part}_np${np}.h5)
    set_tests_properties(mpi.bitwise_${part}_np${np}_vs_np1 PROPERTIES LABELS mpi
                         FIXTURES_REQUIRED "mpi_metis_np1;mpi_${part}_np${np}")
  endforeach()
endforeach()
add_test(NAME mpi.bitwise_blocks_np1_vs_metis_np1 COMMAND ${H5DIFF} ${out}/run_metis_np1.h5 ${out}/run_blocks_np1.h5)
set_tests_properties(mpi.bitwise_blocks_np1_vs_metis_np1 PROPERTIES LABELS mpi
                     FIXTURES_REQUIRED "mpi_metis_np1;mpi_blocks_np1")
