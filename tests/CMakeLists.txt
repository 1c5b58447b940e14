find_package(GTest REQUIRED)
include(GoogleTest)

# Where the shared test meshes live (tests that need them skip when absent).
set(GPURT_MESH_DIR "${PROJECT_SOURCE_DIR}/../shared/meshes" CACHE PATH "Folder of test meshes")

add_subdirectory(headers)
add_subdirectory(unit)
add_subdirectory(golden)
add_subdirectory(oracle)
if(GPURT_HAS_CUDA)
  add_subdirectory(gpu)
endif()
add_subdirectory(cli)
add_subdirectory(docs)
if(GPURT_HAS_MPI)
  add_subdirectory(mpi)
endif()
add_subdirectory(robustness)
