# A user's project: finds an installed gpurt and renders a tiny scene with it.
# Built by the cli.consumer test (tests/cli/consumer_test.sh) against a temporary prefix.
cmake_minimum_required(VERSION 3.24)
project(gpurt_consumer LANGUAGES CXX)

find_package(gpurt REQUIRED)

add_executable(gpurt_consumer main.cpp)
target_link_libraries(gpurt_consumer PRIVATE gpurt::gpurt)
