# Black-box tests of the gpurt program (cli_test.sh, one ctest per case) and the check that
# an installed gpurt works with find_package (consumer_test.sh + tests/consumer).
if(NOT TARGET gpurt_cli)
  message(STATUS "gpurt: the CLI is not built; its tests are skipped")
  return()
endif()

find_program(GPURT_BASH bash REQUIRED)

# A PNG reader independent of the writer: stb_image decodes what stb_image_write wrote.
add_executable(gpurt_png_info png_info.cpp)
target_include_directories(gpurt_png_info SYSTEM PRIVATE ${GPURT_STB_INCLUDE_DIR})
target_link_libraries(gpurt_png_info PRIVATE gpurt_warnings)

get_target_property(gpurt_cli_defs gpurt_cli COMPILE_DEFINITIONS)
if("GPURT_CLI_HAS_CUDA=1" IN_LIST gpurt_cli_defs)
  set(gpurt_cli_cuda 1)
else()
  set(gpurt_cli_cuda 0)
endif()
if("GPURT_CLI_HAS_BENCH=1" IN_LIST gpurt_cli_defs)
  set(gpurt_cli_bench 1)
else()
  set(gpurt_cli_bench 0)
endif()

set(gpurt_cli_cases
  help version bad_arguments render_png size depth_and_stats threads_identical scene_warning
  bad_scenes missing_scene missing_big_mesh scene_is_folder existing_output_kept output_folder_missing
  device_gpu_without_gpu device_auto_fallback sigint sigterm
  progress_line output_formats output_format_errors output_stdout output_stdout_closed output_stdout_terminal output_long_names
  write_interrupted_sigint write_interrupted_sigterm
  bench_runs bad_values suggestions help_texts fallback_note error_after_read_one_line
  devices_command progress_plain bench_quick bench_files spp camera_options quick_look
  gltf_quick_look gltf_errors gltf_scene quick_look_cornell build_option)
foreach(case IN LISTS gpurt_cli_cases)
  add_test(NAME cli.${case}
    COMMAND ${GPURT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh ${case})
  set_tests_properties(cli.${case} PROPERTIES
    SKIP_RETURN_CODE 77
    TIMEOUT 120
    ENVIRONMENT "GPURT=$<TARGET_FILE:gpurt_cli>;PNG_INFO=$<TARGET_FILE:gpurt_png_info>;DATA=${CMAKE_CURRENT_SOURCE_DIR}/data;WORK=${CMAKE_CURRENT_BINARY_DIR}/work/${case};HAS_CUDA=${gpurt_cli_cuda};HAS_BENCH=${gpurt_cli_bench};CONFIG_HPP=${PROJECT_SOURCE_DIR}/include/gpurt/config.hpp;SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()
# The signal and progress cases each keep two cores busy for a few seconds.
set_tests_properties(cli.sigint cli.sigterm cli.progress_line cli.progress_plain PROPERTIES RUN_SERIAL TRUE)

add_test(NAME cli.consumer
  COMMAND ${GPURT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh
    ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/tests/consumer
    ${CMAKE_CURRENT_BINARY_DIR}/work/consumer ${CMAKE_GENERATOR} ${CMAKE_CXX_COMPILER})
set_tests_properties(cli.consumer PROPERTIES TIMEOUT 300)

# Issue 6: --devices and `mpirun -n K gpurt render` (multi_test.sh; docs/multi-gpu.md). The
# MPI cases exist where the build has MPI; devices_identical skips without a GPU.
set(gpurt_multi_cases devices_bad_arguments devices_without_gpu devices_identical)
if(GPURT_HAS_MPI AND GPURT_MPIEXEC)
  list(APPEND gpurt_multi_cases mpi_image_equals_one_process mpi_bad_scene mpi_one_rank_fails
    mpi_output_folder_missing)
endif()
foreach(case IN LISTS gpurt_multi_cases)
  add_test(NAME cli.${case}
    COMMAND ${GPURT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/multi_test.sh ${case})
  set_tests_properties(cli.${case} PROPERTIES
    SKIP_RETURN_CODE 77
    TIMEOUT 300
    ENVIRONMENT "GPURT=$<TARGET_FILE:gpurt_cli>;DATA=${CMAKE_CURRENT_SOURCE_DIR}/data;SCENES=${PROJECT_SOURCE_DIR}/scenes;WORK=${CMAKE_CURRENT_BINARY_DIR}/work/${case};HAS_CUDA=${gpurt_cli_cuda};MPIRUN=${GPURT_MPIEXEC}")
endforeach()
if(GPURT_HAS_MPI AND GPURT_MPIEXEC)
  # Several ranks each keep the cores busy.
  set_tests_properties(cli.mpi_image_equals_one_process PROPERTIES RUN_SERIAL TRUE)
endif()
