# Golden image tests: CPU renders of scenes/ against committed PNGs in ref/, and pixels of
# those PNGs against an independent double-precision tracer (tests/support/independent_whitted.hpp).

# The tool that renders the references (not a test).
add_executable(make_golden make_golden.cpp)
target_link_libraries(make_golden PRIVATE gpurt::gpurt gpurt_warnings)

# `cmake --build <dir> --target golden_refs` rewrites tests/golden/ref/*.png from the current
# code. Only after a deliberate change of the image; look at every PNG before committing.
add_custom_target(golden_refs
  COMMAND make_golden --refs ${PROJECT_SOURCE_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  COMMENT "Regenerating tests/golden/ref/*.png (look at them before committing)"
  VERBATIM)

find_path(GPURT_STB_IMAGE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
add_executable(gpurt_golden_tests test_golden.cpp)
target_link_libraries(gpurt_golden_tests PRIVATE gpurt::gpurt gpurt_warnings GTest::gtest_main)
target_include_directories(gpurt_golden_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_include_directories(gpurt_golden_tests SYSTEM PRIVATE ${GPURT_STB_IMAGE_DIR})
target_compile_definitions(gpurt_golden_tests PRIVATE GPURT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gpurt_golden_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

# gpurt against the independent tracer on random scenes of version 1.2 (SPEC §8): the 1.2
# cases SKIP while gpurt's reader refuses version 1.2; the 1.0 cases of the same generator run
# now. Label spec12.
add_executable(gpurt_independent12_tests test_independent_12.cpp)
target_link_libraries(gpurt_independent12_tests PRIVATE gpurt::gpurt gpurt_warnings GTest::gtest_main)
target_include_directories(gpurt_independent12_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_include_directories(gpurt_independent12_tests SYSTEM PRIVATE ${GPURT_STB_IMAGE_DIR})
gtest_discover_tests(gpurt_independent12_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS spec12)
