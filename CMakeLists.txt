cmake_minimum_required(VERSION 3.24)
project(gpurt VERSION 0.1.0 DESCRIPTION "A small CUDA Whitted ray tracer" LANGUAGES CXX)

# ---- options ---------------------------------------------------------------------------
option(GPURT_ENABLE_CUDA "Build the CUDA renderer and GPU tests when nvcc is found" ON)
option(GPURT_ENABLE_MPI "Build gpurt::mpi, the renderer's \"mpi\" backend, and `mpirun -n K gpurt render` (docs/multi-gpu.md) when MPI is found" ON)
option(GPURT_BUILD_TESTS "Build the tests (top-level builds only)" ${PROJECT_IS_TOP_LEVEL})
option(GPURT_BUILD_CLI "Build the gpurt command-line program (top-level builds only)" ${PROJECT_IS_TOP_LEVEL})
option(GPURT_BUILD_BENCH "Build the benchmark programs (top-level builds only)" ${PROJECT_IS_TOP_LEVEL})
option(GPURT_BUILD_EMBREE_ORACLE "Build the Embree cross-check tests when Embree is found" ON)
set(GPURT_SANITIZE "" CACHE STRING
  "Sanitizers for every C++ target, as -fsanitize takes them, e.g. address,undefined (docs/robustness.md)")
option(GPURT_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; docs/robustness.md)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

set(GPURT_HAS_CUDA OFF)
if(GPURT_ENABLE_CUDA)
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    # `native` fails where there is no GPU (CI); default to Hopper, the card we measure on.
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    enable_language(CUDA)
    set(CMAKE_CUDA_STANDARD 17)
    set(CMAKE_CUDA_STANDARD_REQUIRED ON)
    set(GPURT_HAS_CUDA ON)
  endif()
endif()
message(STATUS "gpurt: CUDA renderer ${GPURT_HAS_CUDA}")

# MPI (Open MPI from Debian: libopenmpi-dev, openmpi-bin) for gpurt::mpi, the library's
# distributed render that the CLI's `mpirun -n K gpurt render` uses.
set(GPURT_HAS_MPI OFF)
if(GPURT_ENABLE_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  find_program(GPURT_MPIEXEC NAMES mpiexec mpirun)
  if(MPI_CXX_FOUND)
    set(GPURT_HAS_MPI ON)
  endif()
endif()
message(STATUS "gpurt: MPI rendering ${GPURT_HAS_MPI}")

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(tinyobjloader REQUIRED)  # io/obj.hpp (OBJ meshes)
find_path(GPURT_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)  # io/exr.hpp (.exr output; Debian: libopenexr-dev)
# io/gltf.hpp (glTF 2.0 models): Debian's libtinygltf-dev ships tinygltf compiled, as
# libtinygltf.so with its JSON parser and stb_image inside; <tiny_gltf.h> then only declares.
find_package(TinyGLTF CONFIG REQUIRED)
find_path(GPURT_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
# libdeflate (Debian: libdeflate-dev) computes the PNG output's CRCs and Adler-32 (io/png.hpp). It has no CMake
# package in Debian 12; the static library is preferred, so that the binaries carried to
# another machine need no libdeflate there.
find_path(GPURT_LIBDEFLATE_INCLUDE_DIR libdeflate.h REQUIRED)
find_library(GPURT_LIBDEFLATE_LIBRARY NAMES libdeflate.a deflate REQUIRED)
# zlib (Debian: zlib1g-dev) compresses the PNG's bands in parallel (io/png.hpp); its shared
# library is on every Linux the binaries go to.
find_package(ZLIB REQUIRED)

# Sanitized build (docs/robustness.md): every C++ compile and link of this project, any
# sanitizer report fails the program (no recovery).
if(GPURT_SANITIZE)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fsanitize=${GPURT_SANITIZE}>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize-recover=all>
                      $<$<COMPILE_LANGUAGE:CXX>:-fno-omit-frame-pointer>)
  add_link_options($<$<LINK_LANGUAGE:CXX>:-fsanitize=${GPURT_SANITIZE}>)
  if(GPURT_SANITIZE MATCHES "undefined")
    # stb_image_write's JPEG encoder (io/image_write.hpp) shifts negative ints left
    # (stbiw__jpg_writeBits): undefined before C++20, two's complement with every compiler,
    # and not gpurt's code; UBSan's shift-base check would stop every .jpg write.
    add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-fno-sanitize=shift-base>)
  endif()
  message(STATUS "gpurt: sanitizers ${GPURT_SANITIZE}")
endif()

# ---- the header-only library -----------------------------------------------------------
# gpurt::core: the GPURT_HD core (math, geometry, camera, shading, traversal, the pixel
# path, the scene model), GLM only. gpurt::io: the readers and writers of include/gpurt/io/
# (tinyobjloader, tinygltf, stb, libdeflate, zlib). gpurt::gpurt: both, with the threads of the CPU renderer and the
# BVH builder (cpu/, render/) and the CUDA layer (cuda/, for nvcc). docs/design.md says
# which header is in which.
include(GNUInstallDirs)  # before the targets: their INSTALL_INTERFACE names CMAKE_INSTALL_INCLUDEDIR
add_library(gpurt_core INTERFACE)
add_library(gpurt::core ALIAS gpurt_core)
set_target_properties(gpurt_core PROPERTIES EXPORT_NAME core)
target_include_directories(gpurt_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(gpurt_core INTERFACE glm::glm)
target_compile_features(gpurt_core INTERFACE cxx_std_17)
# GLM 0.9.9.8 under nvcc 13: #20012 warns on its defaulted __host__ __device__ functions.
target_compile_options(gpurt_core INTERFACE
  $<$<COMPILE_LANGUAGE:CUDA>:-diag-suppress=20012 --expt-relaxed-constexpr>)

add_library(gpurt_io INTERFACE)
add_library(gpurt::io ALIAS gpurt_io)
set_target_properties(gpurt_io PROPERTIES EXPORT_NAME io)
target_include_directories(gpurt_io SYSTEM INTERFACE $<BUILD_INTERFACE:${GPURT_STB_INCLUDE_DIR}>
  $<BUILD_INTERFACE:${GPURT_LIBDEFLATE_INCLUDE_DIR}>)
target_link_libraries(gpurt_io INTERFACE gpurt_core tinyobjloader::tinyobjloader Threads::Threads TinyGLTF::TinyGLTF
  ZLIB::ZLIB $<BUILD_INTERFACE:${GPURT_LIBDEFLATE_LIBRARY}>)

add_library(gpurt INTERFACE)
add_library(gpurt::gpurt ALIAS gpurt)
target_link_libraries(gpurt INTERFACE gpurt_core gpurt_io Threads::Threads)

# io/exr.hpp and io/image_write.hpp (the writers by extension) need OpenEXR, a shared
# library: a separate target, so that what only renders (the GPU tests, the benchmarks)
# does not depend on it.
add_library(gpurt_exr INTERFACE)
add_library(gpurt::exr ALIAS gpurt_exr)
set_target_properties(gpurt_exr PROPERTIES EXPORT_NAME exr)
target_link_libraries(gpurt_exr INTERFACE gpurt OpenEXR::OpenEXR)

# Warnings for our own targets (not exported to users).
add_library(gpurt_warnings INTERFACE)
target_compile_options(gpurt_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wshadow>
  $<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=-Wall,-Wextra>)

# gpurt::mpi: render/ranks.hpp's Ranks over MPI (gpurt/mpi/ranks.hpp), the one compiled part
# of the library, so that mpi.h stays out of the programs that embed it. Only where MPI is found.
set(gpurt_installed_targets gpurt_core gpurt_io gpurt gpurt_exr)
if(GPURT_HAS_MPI)
  add_library(gpurt_mpi STATIC src/mpi/ranks.cpp)
  add_library(gpurt::mpi ALIAS gpurt_mpi)
  set_target_properties(gpurt_mpi PROPERTIES EXPORT_NAME mpi POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(gpurt_mpi PUBLIC gpurt MPI::MPI_CXX PRIVATE $<BUILD_INTERFACE:gpurt_warnings>)
  list(APPEND gpurt_installed_targets gpurt_mpi)
endif()

# ---- install and package ---------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS ${gpurt_installed_targets} EXPORT gpurtTargets)
install(DIRECTORY include/gpurt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT gpurtTargets NAMESPACE gpurt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gpurt)
configure_package_config_file(cmake/gpurtConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/gpurtConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gpurt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gpurtConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gpurtConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gpurtConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gpurt)

# ---- programs and tests ----------------------------------------------------------------
if(GPURT_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(GPURT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(GPURT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GPURT_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(fuzz)
endif()
