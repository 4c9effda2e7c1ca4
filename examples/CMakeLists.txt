# examples: each is built and run as a test (label `example`) and fails when its solve does not
# converge or one of its checks fails.
set(DD_OPT_EXAMPLES custom_energy mass_spring neo_hookean_membrane graph_smoothing)
foreach(example IN LISTS DD_OPT_EXAMPLES)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE dd_opt::dd_opt)
  if(DD_OPT_BUILD_TESTS)
    add_test(NAME example:${example} COMMAND example_${example})
    set_tests_properties(example:${example} PROPERTIES LABELS example TIMEOUT 120)
  endif()
endforeach()

if(DD_OPT_BUILD_TESTS)
  # docs/custom-energy.md shows custom_energy.cpp verbatim and excerpts of the others; this keeps
  # them identical (see check_doc_example.cmake).
  add_test(NAME docs:custom_energy_example_in_sync
    COMMAND "${CMAKE_COMMAND}"
      "-DDOC=${PROJECT_SOURCE_DIR}/docs/custom-energy.md"
      "-DSOURCES=${CMAKE_CURRENT_SOURCE_DIR}/custom_energy.cpp$<SEMICOLON>${CMAKE_CURRENT_SOURCE_DIR}/mass_spring.cpp$<SEMICOLON>${CMAKE_CURRENT_SOURCE_DIR}/neo_hookean_membrane.cpp"
      "-DOUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/from_doc"
      -P "${CMAKE_CURRENT_SOURCE_DIR}/check_doc_example.cmake")
  set_tests_properties(docs:custom_energy_example_in_sync PROPERTIES LABELS docs TIMEOUT 60)
endif()

# Distortion-optimization examples, on the problem libraries (dd_opt::uv, dd_opt::deform) and the
# shipped data, each run as a test like the others.
if(DD_OPT_BUILD_APPS)
  set(data ${PROJECT_SOURCE_DIR}/data)
  foreach(example uv_disk deform_gecko twist_bar)
    add_executable(example_${example} ${example}.cpp)
  endforeach()
  target_link_libraries(example_uv_disk PRIVATE dd_opt::uv dd_opt::mesh)
  target_link_libraries(example_deform_gecko PRIVATE dd_opt::deform dd_opt::mesh)
  target_link_libraries(example_twist_bar PRIVATE dd_opt::deform)
  if(DD_OPT_BUILD_TESTS)
    add_test(NAME example:uv_disk COMMAND example_uv_disk ${data}/cat_f1500.obj ${CMAKE_CURRENT_BINARY_DIR}/cat_uv.obj)
    add_test(NAME example:deform_gecko COMMAND example_deform_gecko ${data}/gecko.obj ${data}/gecko_constraints.txt)
    add_test(NAME example:twist_bar COMMAND example_twist_bar 180)
    set_tests_properties(example:uv_disk example:deform_gecko example:twist_bar PROPERTIES LABELS example TIMEOUT 120)
  endif()
endif()
