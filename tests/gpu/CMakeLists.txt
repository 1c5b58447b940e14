# GPU tests (issue 3): GoogleTest compiled by nvcc. Every test that needs a device skips
# (GTEST_SKIP) where none is present, so CI builds and runs this binary and skips those;
# the host-only generator/writer tests run everywhere. tools/gpu-suite.sh runs it on the
# device machine with GPURT_SOURCE_DIR pointing at that checkout.
file(GLOB GPURT_GPU_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cu)
find_path(GPURT_STB_IMAGE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
add_executable(gpurt_gpu_tests ${GPURT_GPU_TEST_SOURCES})
target_link_libraries(gpurt_gpu_tests PRIVATE gpurt::gpurt gpurt_warnings GTest::gtest_main)
# tests/golden: golden_cases.hpp, the golden set GpuRender.GoldenSetMatchesCpuAndCommittedPngs renders.
target_include_directories(gpurt_gpu_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/golden)
target_include_directories(gpurt_gpu_tests SYSTEM PRIVATE ${GPURT_STB_IMAGE_DIR})
target_compile_definitions(gpurt_gpu_tests PRIVATE GPURT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The binary runs on a machine without this one's shared libraries: static CUDA runtime.
set_target_properties(gpurt_gpu_tests PROPERTIES CUDA_RUNTIME_LIBRARY Static)
gtest_discover_tests(gpurt_gpu_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 300)
