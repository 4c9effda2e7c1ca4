# The `dd_opt` Python module (pybind11 from Debian): the package dd_opt/ (pure Python, the type
# stubs) with its compiled core dd_opt._core, assembled in ${CMAKE_BINARY_DIR}/python so that
# PYTHONPATH=build/release/python works from the build tree, and installed under the
# interpreter's site-packages (Debian's dist-packages) by `cmake --install`.
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

set(DD_OPT_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/dd_opt)
# The pieces that instantiate the solvers (one registry per dimension) compile apart, in
# parallel; the bindings and helpers form one unit.
pybind11_add_module(dd_opt_python MODULE NO_EXTRAS
  src/module.cpp src/arrays.cpp src/hook.cpp src/composed.cpp src/composed_2d.cpp src/composed_3d.cpp)
set_target_properties(dd_opt_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${DD_OPT_PYTHON_PACKAGE_DIR}
  UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
set_source_files_properties(src/composed_2d.cpp src/composed_3d.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(dd_opt_python PRIVATE dd_opt::dd_opt dd_opt::isotropic dd_opt::mesh dd_opt::uv dd_opt::deform
  dd_opt::elastodynamics nlohmann_json::nlohmann_json)
target_compile_options(dd_opt_python PRIVATE -Wall -Wextra)

set(DD_OPT_PYTHON_FILES dd_opt/__init__.py dd_opt/__init__.pyi dd_opt/py.typed)
foreach(file IN LISTS DD_OPT_PYTHON_FILES)
  configure_file(${file} ${CMAKE_BINARY_DIR}/python/${file} COPYONLY)
endforeach()

# Debian's layout: /usr installs into lib/python3/dist-packages (the system's packages), any
# other prefix into lib/python3.X/dist-packages (on Debian's sys.path for /usr/local).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_dd_opt_python_dir lib/python3/dist-packages)
else()
  set(_dd_opt_python_dir lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(DD_OPT_PYTHON_INSTALL_DIR ${_dd_opt_python_dir} CACHE STRING
  "Where `cmake --install` puts the dd_opt Python package (relative to the prefix)")
install(TARGETS dd_opt_python LIBRARY DESTINATION ${DD_OPT_PYTHON_INSTALL_DIR}/dd_opt)
foreach(file IN LISTS DD_OPT_PYTHON_FILES)
  install(FILES ${file} DESTINATION ${DD_OPT_PYTHON_INSTALL_DIR}/dd_opt)
endforeach()

if(DD_OPT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
