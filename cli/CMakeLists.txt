# The gpurt program (docs/cli.md). Its GPU half is gpu_backend.cu where the build has CUDA,
# else gpu_backend_none.cpp; `gpurt bench` joins from bench/ (the library gpurt_bench_cmd)
# when the benchmarks are built.
find_package(CLI11 CONFIG REQUIRED)

set(gpurt_cli_sources main.cpp command_line.cpp arguments.cpp render_options.cpp render_command.cpp output_options.cpp
  interrupt.cpp progress.cpp)
set(gpurt_cli_has_cuda 0)
if(GPURT_HAS_CUDA AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gpu_backend.cu)
  list(APPEND gpurt_cli_sources gpu_backend.cu)
  set(gpurt_cli_has_cuda 1)
  # The architectures named in messages about a GPU the kernels cannot run on.
  string(REPLACE ";" ", sm_" gpurt_cli_arch_text "sm_${CMAKE_CUDA_ARCHITECTURES}")
  set_source_files_properties(gpu_backend.cu PROPERTIES COMPILE_DEFINITIONS "GPURT_CUDA_ARCH_TEXT=\"${gpurt_cli_arch_text}\"")
else()
  list(APPEND gpurt_cli_sources gpu_backend_none.cpp)
endif()
# --devices (docs/multi-gpu.md).
list(APPEND gpurt_cli_sources device_list.cpp)

# `gpurt bench` lives in bench/ (bench_command.cpp, the static library gpurt_bench_cmd, defined
# there after this folder: a target named here is resolved when the build is generated). It
# uses this folder's backend.hpp, whose functions this program defines.
set(gpurt_cli_has_bench OFF)
if(GPURT_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/bench_command.cpp)
  set(gpurt_cli_has_bench ON)
endif()
message(STATUS "gpurt: CLI with CUDA backend ${gpurt_cli_has_cuda}, bench ${gpurt_cli_has_bench}")

add_executable(gpurt_cli ${gpurt_cli_sources})
set_target_properties(gpurt_cli PROPERTIES OUTPUT_NAME gpurt)
target_include_directories(gpurt_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gpurt_cli PRIVATE gpurt::gpurt gpurt::exr gpurt_warnings CLI11::CLI11)
if(GPURT_BUILD_TESTS)
  # The pause before the final rename that tests/cli's write_interrupted case needs.
  target_compile_definitions(gpurt_cli PRIVATE GPURT_CLI_TEST_HOOKS=1)
endif()
target_compile_definitions(gpurt_cli PRIVATE GPURT_CLI_HAS_CUDA=${gpurt_cli_has_cuda})
if(GPURT_HAS_MPI)
  # One frame over the ranks of `mpirun -n K gpurt render`: the library's "mpi" backend.
  target_link_libraries(gpurt_cli PRIVATE gpurt::mpi)
  target_compile_definitions(gpurt_cli PRIVATE GPURT_CLI_HAS_MPI=1)
endif()
if(gpurt_cli_has_bench)
  target_link_libraries(gpurt_cli PRIVATE gpurt_bench_cmd)
  target_compile_definitions(gpurt_cli PRIVATE GPURT_CLI_HAS_BENCH=1)
endif()

install(TARGETS gpurt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
