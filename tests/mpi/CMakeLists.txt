# The library's "mpi" backend (gpurt::mpi, render/ranks.hpp) run by mpirun: 2 and 3 ranks
# (mpi_test.sh skips where mpirun is absent). Built where the build has MPI.
add_executable(gpurt_mpi_render_test test_mpi_render.cpp)
target_link_libraries(gpurt_mpi_render_test PRIVATE gpurt::mpi gpurt_warnings)
target_include_directories(gpurt_mpi_render_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
find_program(GPURT_BASH bash REQUIRED)
foreach(n 2 3)
  add_test(NAME mpi.render_${n}_ranks
    COMMAND ${GPURT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/mpi_test.sh "${GPURT_MPIEXEC}" $<TARGET_FILE:gpurt_mpi_render_test> ${n})
  set_tests_properties(mpi.render_${n}_ranks PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
endforeach()
