# Embree cross-check of gpurt's nearest hits (issue 2, item 6, "oracle"). Test-only: Embree
# is never linked into the library. Without Embree (or with GPURT_BUILD_EMBREE_ORACLE=OFF)
# nothing is added.
if(NOT GPURT_BUILD_EMBREE_ORACLE)
  message(STATUS "gpurt: Embree oracle tests disabled (GPURT_BUILD_EMBREE_ORACLE=OFF)")
  return()
endif()
find_package(embree 3 QUIET)
find_package(tinyobjloader QUIET)
if(NOT embree_FOUND OR NOT tinyobjloader_FOUND)
  message(STATUS "gpurt: Embree 3 or tinyobjloader not found, Embree oracle tests not built "
                 "(Debian: apt-get install libembree-dev libtinyobjloader-dev)")
  return()
endif()
message(STATUS "gpurt: Embree oracle tests with Embree ${embree_VERSION}")

# test_embree_mesh_scale.cpp: issue 4 item 4, millions of rays on the bunny and dragon
# through the BVH; it reuses the mesh-rays rays of bench/mesh_rays_workload.hpp.
# test_embree_primitives.cpp: issue 15, the format 1.3 primitives against Embree on their
# tessellation (bench/primitives_workload.hpp), with a bound on the difference.
add_executable(gpurt_oracle_tests test_embree_oracle.cpp test_embree_mesh_scale.cpp test_embree_primitives.cpp)
target_link_libraries(gpurt_oracle_tests PRIVATE
  gpurt::gpurt gpurt_warnings embree tinyobjloader::tinyobjloader GTest::gtest_main)
target_include_directories(gpurt_oracle_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/bench)
target_compile_definitions(gpurt_oracle_tests PRIVATE GPURT_MESH_DIR="${GPURT_MESH_DIR}")
gtest_discover_tests(gpurt_oracle_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS oracle)
