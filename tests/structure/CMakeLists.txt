# Source-structure checks (no build needed): the backend seam and the folder layering of
# include/dd_opt (see check_structure.cmake).
foreach(check seam layers)
  add_test(NAME structure:${check}
    COMMAND "${CMAKE_COMMAND}" -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DCHECK=${check}
            -P "${CMAKE_CURRENT_SOURCE_DIR}/check_structure.cmake")
  set_tests_properties(structure:${check} PROPERTIES LABELS structure)
endforeach()
