# A program of its own that embeds gpurt (issue 3, item 6): it finds an installed gpurt with
# find_package, includes its headers and traces primary rays in its own CUDA kernel.
#
#   cmake -S . -B build -DGPURT_ENABLE_CUDA=ON && cmake --build build && cmake --install build --prefix /tmp/gpurt
#   cmake -S examples -B build-examples -G Ninja -DCMAKE_PREFIX_PATH=/tmp/gpurt
#   cmake --build build-examples
#   build-examples/depth_image scenes/whitted.txt depth.png [--normals] [--check]
cmake_minimum_required(VERSION 3.24)
if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
  set(CMAKE_CUDA_ARCHITECTURES 90)  # Hopper, the card gpurt is measured on; `native` fails without a GPU
endif()
project(gpurt_examples LANGUAGES CXX CUDA)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CUDA_STANDARD 17)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(gpurt 0.1 REQUIRED)

add_executable(depth_image depth_image.cu)
target_link_libraries(depth_image PRIVATE gpurt::gpurt)
# Static CUDA runtime: the binary needs only the driver where it runs.
set_target_properties(depth_image PROPERTIES CUDA_RUNTIME_LIBRARY Static)
# gpurt's interface carries tinyobjloader (for io/obj.hpp), a shared library on Debian that
# this program never calls: link only what is used, so the binary runs where it is absent.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(depth_image PRIVATE LINKER:--as-needed)
endif()
