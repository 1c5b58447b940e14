# libFuzzer targets (clang only; root option GPURT_BUILD_FUZZERS). docs/robustness.md.
#   fuzz_scene  parse_scene_text (scene files 1.0 / 1.1, <Mesh> kept inside fuzz/meshes)
#   fuzz_obj    load_obj + tinyobjloader (compiled from its header, instrumented)
#   fuzz_mtl    MTL libraries: the input as m.mtl beside a fixed OBJ, through load_obj
#   fuzz_args   the gpurt command line (cli/command_line.cpp, render's and bench's options)
#   fuzz_gltf   parse_gltf_file + place_gltf (io/gltf.hpp) + tinygltf (compiled from its header,
#               instrumented, with nlohmann-json3-dev's parser)
# Each is also a ctest that replays its corpus in fuzz/corpus/<target> once.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GPURT_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# _GLIBCXX_ASSERTIONS: libstdc++ checks every vector[] index, so an overrun within a
# vector's capacity (which ASan cannot see) is a finding too.
set(GPURT_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
set(GPURT_FUZZ_DEFINES _GLIBCXX_ASSERTIONS)
# fuzz_args compiles the CLI's parsing sources with it (CLI11 is header-only).
find_package(CLI11 CONFIG REQUIRED)
set(fuzz_args_sources
  ${PROJECT_SOURCE_DIR}/cli/command_line.cpp ${PROJECT_SOURCE_DIR}/cli/arguments.cpp
  ${PROJECT_SOURCE_DIR}/cli/render_options.cpp ${PROJECT_SOURCE_DIR}/bench/bench_options.cpp)
foreach(target scene obj mtl args gltf)
  add_executable(fuzz_${target} fuzz_${target}.cpp ${fuzz_${target}_sources})
  target_compile_options(fuzz_${target} PRIVATE ${GPURT_FUZZ_FLAGS})
  target_link_options(fuzz_${target} PRIVATE ${GPURT_FUZZ_FLAGS})
  target_compile_definitions(fuzz_${target} PRIVATE ${GPURT_FUZZ_DEFINES} GPURT_FUZZ_MESH_DIR="${CMAKE_CURRENT_SOURCE_DIR}/meshes")
  target_include_directories(fuzz_${target} PRIVATE $<TARGET_PROPERTY:gpurt::gpurt,INTERFACE_INCLUDE_DIRECTORIES>)
  target_link_libraries(fuzz_${target} PRIVATE glm::glm)
  if(target STREQUAL "args")
    target_include_directories(fuzz_args PRIVATE ${PROJECT_SOURCE_DIR}/cli ${PROJECT_SOURCE_DIR}/bench)
    target_compile_definitions(fuzz_args PRIVATE GPURT_CLI_HAS_BENCH=1)
    target_link_libraries(fuzz_args PRIVATE CLI11::CLI11 Threads::Threads)
  endif()
  if(TRUE)
    # Replays every corpus file once (-runs=0): a regression test for each finding kept there.
    add_test(NAME fuzz.${target}.corpus
      COMMAND fuzz_${target} -runs=0 -rss_limit_mb=2048 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz.${target}.corpus PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# Seed helper: the scene texts of the reader's unit tests, written out (make_seed_corpus.sh).
find_package(GTest QUIET)
if(GTest_FOUND)
  add_executable(fuzz_dump_unit_cases dump_unit_cases.cpp)
  target_link_libraries(fuzz_dump_unit_cases PRIVATE gpurt::gpurt GTest::gtest)
endif()
