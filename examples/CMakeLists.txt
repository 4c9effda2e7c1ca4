# examples
add_executable(example_custom_energy custom_energy.cpp)
target_link_libraries(example_custom_energy PRIVATE dd_opt::dd_opt)
if(DD_OPT_BUILD_TESTS)
  add_test(NAME example:custom_energy COMMAND example_custom_energy)
  # docs/custom-energy.md shows examples/custom_energy.cpp verbatim; this keeps them identical.
  add_test(NAME docs:custom_energy_example_in_sync
    COMMAND "${CMAKE_COMMAND}"
      "-DDOC=${PROJECT_SOURCE_DIR}/docs/custom-energy.md"
      "-DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/custom_energy.cpp"
      "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/custom_energy_from_doc.cpp"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/check_doc_example.cmake")
  set_tests_properties(example:custom_energy PROPERTIES LABELS example TIMEOUT 120)
  set_tests_properties(docs:custom_energy_example_in_sync PROPERTIES LABELS docs TIMEOUT 60)
endif()
