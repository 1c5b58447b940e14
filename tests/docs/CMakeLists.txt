# The docs test (docs_test.sh; conventions in docs/design.md, "Docs that are tested"): every
# shell block of the README and docs/ runs against this build's gpurt, and every relative
# link stays inside the repository and names a file that exists.
find_program(GPURT_BASH bash REQUIRED)
add_test(NAME docs.links COMMAND ${GPURT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/docs_test.sh links ${PROJECT_SOURCE_DIR})
if(TARGET gpurt_cli)
  add_test(NAME docs.commands
    COMMAND ${GPURT_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/docs_test.sh commands $<TARGET_FILE:gpurt_cli>
      ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
  # Renders keep both cores busy for a few seconds.
  set_tests_properties(docs.commands PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
