# Robustness and user-facing checks of the executables (label robust): bad input, unwritable and
# full output, step budget, runtime guard, interruption and restart, XDMF, report, the load-impulse count, --help,
# the study driver.
find_program(BASH bash REQUIRED)
foreach(check help bad_case unwritable disk_full step_budget nan_guard interrupt xdmf report impulses study)
  add_test(NAME robust.${check}
           COMMAND ${BASH} ${CMAKE_CURRENT_SOURCE_DIR}/robust.sh ${check} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/${check})
  set_tests_properties(robust.${check} PROPERTIES LABELS "robust;mpi" TIMEOUT 600 PROCESSORS 2)
endforeach()
