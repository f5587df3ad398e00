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

# The serial solver without hooks gives the same histories as the decomposed runs.
add_test(NAME mpi.run_serial_solver COMMAND $<TARGET_FILE:archdem_mpi_run> ${out}/run_serial.h5 --serial)
set_tests_properties(mpi.run_serial_solver PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}"
                     FIXTURES_SETUP mpi_serial)
foreach(np 1 3)
  add_test(NAME mpi.bitwise_serial_vs_metis_np${np}
           COMMAND ${H5DIFF} ${out}/run_serial.h5 ${out}/run_metis_np${np}.h5 /histories /histories)
  set_tests_properties(mpi.bitwise_serial_vs_metis_np${np} PROPERTIES LABELS mpi
                       FIXTURES_REQUIRED "mpi_serial;mpi_metis_np${np}")
endforeach()

# End to end: archdem-build a Prestwood case, run archdem-mpi on 1, 2, 3, 4 ranks, compare results.h5
# bitwise: a run's results must not depend on the number of ranks (docs/parallel.md); 4 ranks are
# oversubscribed on a 2-core machine.
add_test(NAME mpi.app_build_case
         COMMAND $<TARGET_FILE:archdem-build> ${PROJECT_SOURCE_DIR}/cases/prestwood/prestwood-default.toml
                 -o ${out}/app_case.h5)
set_tests_properties(mpi.app_build_case PROPERTIES LABELS mpi FIXTURES_SETUP mpi_app_case)
foreach(np 1 2 3 4)
  add_test(NAME mpi.app_run_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} -n ${np} --oversubscribe $<TARGET_FILE:archdem-mpi> ${out}/app_case.h5
                   -o ${out}/app_np${np} --max-steps 600)
  set_tests_properties(mpi.app_run_np${np} PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}"
                       FIXTURES_REQUIRED mpi_app_case FIXTURES_SETUP mpi_app_np${np} TIMEOUT 600 PROCESSORS ${np})
endforeach()
foreach(np 2 3 4)
  add_test(NAME mpi.app_bitwise_np${np}_vs_np1
           COMMAND ${H5DIFF} ${out}/app_np1/results.h5 ${out}/app_np${np}/results.h5)
  set_tests_properties(mpi.app_bitwise_np${np}_vs_np1 PROPERTIES LABELS mpi
                       FIXTURES_REQUIRED "mpi_app_np1;mpi_app_np${np}")
endforeach()
# The summary's per-rank block (zones, contacts and phase timers of each rank; docs/parallel.md).
find_program(DEBIAN_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
foreach(np 2 3)
  add_test(NAME mpi.app_summary_by_rank_np${np}
           COMMAND ${DEBIAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_by_rank.py ${out}/app_np1/summary.json
                   ${out}/app_np${np}/summary.json ${np})
  set_tests_properties(mpi.app_summary_by_rank_np${np} PROPERTIES LABELS mpi
                       FIXTURES_REQUIRED "mpi_app_np1;mpi_app_np${np}")
endforeach()
# A missing case file fails on every rank with a message, no hang.
add_test(NAME mpi.app_bad_case_np2
         COMMAND ${MPIEXEC_EXECUTABLE} -n 2 --oversubscribe $<TARGET_FILE:archdem-mpi> ${out}/no_such_case.h5
                 -o ${out}/app_bad)
set_tests_properties(mpi.app_bad_case_np2 PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}" WILL_FAIL TRUE
                     TIMEOUT 60)

# Checkpoint at step 200 on 2 ranks, restart on 3 and on 1 rank: the histories and final fields equal
# those of the uninterrupted 600-step run (bitwise).
add_test(NAME mpi.app_checkpoint_np2
         COMMAND ${MPIEXEC_EXECUTABLE} -n 2 --oversubscribe $<TARGET_FILE:archdem-mpi> ${out}/app_case.h5
                 -o ${out}/app_ck --max-steps 300 --checkpoint-every 200)
set_tests_properties(mpi.app_checkpoint_np2 PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}"
                     FIXTURES_REQUIRED mpi_app_case FIXTURES_SETUP mpi_app_ck TIMEOUT 600 PROCESSORS 2
                     PASS_REGULAR_EXPRESSION "checkpoint at step 200:.*done: 300 steps")
foreach(np 1 3)
  add_test(NAME mpi.app_restart_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} -n ${np} --oversubscribe $<TARGET_FILE:archdem-mpi> ${out}/app_case.h5
                   -o ${out}/app_rs${np} --max-steps 600 --restart ${out}/app_ck/checkpoint.h5)
  set_tests_properties(mpi.app_restart_np${np} PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}"
                       FIXTURES_REQUIRED mpi_app_ck FIXTURES_SETUP mpi_app_rs${np} TIMEOUT 600 PROCESSORS ${np}
                       # It must continue from the checkpoint, not start again (same end state either way).
                       PASS_REGULAR_EXPRESSION "restart from [^\n]* at step 200 .*done: 600 steps")
  add_test(NAME mpi.app_restart_np${np}_histories_equal
           COMMAND ${H5DIFF} ${out}/app_np1/results.h5 ${out}/app_rs${np}/results.h5 /histories /histories)
  add_test(NAME mpi.app_restart_np${np}_fields_equal
           COMMAND ${H5DIFF} ${out}/app_np1/results.h5 ${out}/app_rs${np}/results.h5 /fields/0_gravity /fields/0_gravity)
  set_tests_properties(mpi.app_restart_np${np}_histories_equal mpi.app_restart_np${np}_fields_equal PROPERTIES
                       LABELS mpi FIXTURES_REQUIRED "mpi_app_np1;mpi_app_rs${np}")
endforeach()

# Hinges from face records gathered across ranks equal the serial find_hinges (np 1, 2, 3).
add_executable(archdem_mpi_hinges mpi_hinges.cpp)
target_link_libraries(archdem_mpi_hinges PRIVATE archdem)
target_include_directories(archdem_mpi_hinges PRIVATE ${PROJECT_SOURCE_DIR}/src)
foreach(np 1 2 3)
  add_test(NAME mpi.hinges_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} -n ${np} --oversubscribe $<TARGET_FILE:archdem_mpi_hinges>)
  set_tests_properties(mpi.hinges_np${np} PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}" TIMEOUT 120
                       PROCESSORS ${np})
endforeach()

# The run driver (src/run/run.hpp) in-process on 1 and 2 ranks: exit statuses, stage sequence, output
# files; a run interrupted in its second stage and restarted ends with the uninterrupted run's histories.
add_executable(archdem_mpi_run_driver mpi_run_driver.cpp)
target_link_libraries(archdem_mpi_run_driver PRIVATE archdem)
target_include_directories(archdem_mpi_run_driver PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
foreach(np 1 2)
  add_test(NAME mpi.run_driver_np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} -n ${np} --oversubscribe $<TARGET_FILE:archdem_mpi_run_driver>
                   ${out}/run_driver_np${np})
  set_tests_properties(mpi.run_driver_np${np} PROPERTIES LABELS mpi ENVIRONMENT "${MPI_TEST_ENV}" TIMEOUT 300
                       PROCESSORS ${np} FIXTURES_SETUP mpi_run_driver_np${np})
  add_test(NAME mpi.run_driver_np${np}_restart_histories_equal
           COMMAND ${H5DIFF} ${out}/run_driver_np${np}/full/results.h5 ${out}/run_driver_np${np}/restart/results.h5
                   /histories /histories)
  # The end state too (h5diff passes datasets of different lengths as "not comparable": the step
  # counts are checked in the run above).
  add_test(NAME mpi.run_driver_np${np}_restart_fields_equal
           COMMAND ${H5DIFF} ${out}/run_driver_np${np}/full/results.h5 ${out}/run_driver_np${np}/restart/results.h5
                   /fields/1_load /fields/1_load)
  set_tests_properties(mpi.run_driver_np${np}_restart_histories_equal mpi.run_driver_np${np}_restart_fields_equal
                       PROPERTIES LABELS mpi FIXTURES_REQUIRED mpi_run_driver_np${np})
endforeach()
