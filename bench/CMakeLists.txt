# Benchmark programs (not tests): see docs/performance.md for how they are run.
find_package(tinyobjloader REQUIRED)

# `gpurt bench` (docs/performance.md): the subcommand's options and run, linked into the gpurt
# program (cli/CMakeLists.txt), which defines the GPU backend of cli/backend.hpp it calls.
if(GPURT_BUILD_CLI)
  find_package(CLI11 CONFIG REQUIRED)
  add_library(gpurt_bench_cmd STATIC bench_command.cpp bench_options.cpp)
  target_include_directories(gpurt_bench_cmd PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${PROJECT_SOURCE_DIR}/cli)
  target_link_libraries(gpurt_bench_cmd PUBLIC gpurt::gpurt CLI11::CLI11 PRIVATE gpurt_warnings)
  target_compile_definitions(gpurt_bench_cmd PRIVATE GPURT_BENCH_HAS_CUDA=$<BOOL:${GPURT_HAS_CUDA}>)
endif()
if(GPURT_HAS_CUDA)
  add_executable(gpurt_mesh_rays mesh_rays.cu)
  target_link_libraries(gpurt_mesh_rays PRIVATE gpurt::gpurt gpurt_warnings tinyobjloader::tinyobjloader)
  target_compile_options(gpurt_mesh_rays PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-Xptxas=-v>)
endif()
find_package(embree 3 QUIET)
if(embree_FOUND)
  add_executable(gpurt_embree_peer embree_peer.cpp)
  target_link_libraries(gpurt_embree_peer PRIVATE gpurt::gpurt gpurt_warnings tinyobjloader::tinyobjloader embree)
  # tests/support/embree_scene.hpp: the Embree scene building it shares with tests/oracle.
  target_include_directories(gpurt_embree_peer PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endif()
if(GPURT_HAS_CUDA)
  add_executable(gpurt_render_scene render_scene.cu)
  target_link_libraries(gpurt_render_scene PRIVATE gpurt::gpurt gpurt_warnings)
endif()
add_executable(gpurt_bvh_build bvh_build.cpp)
target_link_libraries(gpurt_bvh_build PRIVATE gpurt::gpurt gpurt_warnings)
# glTF against OBJ load time of one mesh (issue 14; docs/performance.md).
add_executable(gpurt_load_gltf load_gltf.cpp)
target_link_libraries(gpurt_load_gltf PRIVATE gpurt::gpurt gpurt_warnings)
# The CPU paths on the mesh-rays workload: binary BVH, the host's wide BVH, and Embree's
# rtcIntersect1 where Embree is installed (docs/performance.md, "CPU path on SIMD").
add_executable(gpurt_cpu_rays cpu_rays.cpp)
target_link_libraries(gpurt_cpu_rays PRIVATE gpurt::gpurt gpurt_warnings tinyobjloader::tinyobjloader)
if(embree_FOUND)
  target_link_libraries(gpurt_cpu_rays PRIVATE embree)
  target_include_directories(gpurt_cpu_rays PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(gpurt_cpu_rays PRIVATE GPURT_CPU_RAYS_HAS_EMBREE=1)
endif()
