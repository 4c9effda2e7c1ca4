# pytest, one ctest entry per file (label `python`), with the module of this build tree.
set(_dd_opt_python_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python"
  "PYTHONDONTWRITEBYTECODE=1"
  "DD_OPT_PROJECT_DATA_DIR=${DD_OPT_PROJECT_DATA_DIR}"
  "DD_OPT_SHARED_DATA_DIR=${DD_OPT_SHARED_DATA_DIR}"
  "DD_OPT_EXAMPLES_DIR=${PROJECT_SOURCE_DIR}/examples/python"
  "MPLBACKEND=Agg"
  "DD_OPT_CLI=$<TARGET_FILE:dd_opt_cli>")
file(GLOB _dd_opt_python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(test_file IN LISTS _dd_opt_python_tests)
  get_filename_component(test_name ${test_file} NAME_WE)
  add_test(NAME python:${test_name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python:${test_name} PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT "${_dd_opt_python_env}")
endforeach()
