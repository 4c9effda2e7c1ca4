# A project outside dd_opt's tree, as a user writes it: it finds the installed package and links
# the exported targets. Configured, built and run by ../run_consumer.cmake (ctest "install:consumer").
#   dd_opt_consumer                  the generic library only (dd_opt::dd_opt)
#   dd_opt_consumer_elastodynamics   components mesh + elastodynamics: a tet box read and stepped with DOT
#   dd_opt_consumer_uv               component uv: a disk parameterized without flipped triangles
# DD_OPT_CONSUMER_COMPONENTS=OFF (a dd_opt built without its problems) builds the first only.
cmake_minimum_required(VERSION 3.22)
project(dd_opt_consumer LANGUAGES CXX)

option(DD_OPT_CONSUMER_COMPONENTS "Also build the programs that use the problem components" ON)
if(DD_OPT_CONSUMER_COMPONENTS)
  find_package(dd_opt CONFIG REQUIRED COMPONENTS mesh isotropic elastodynamics uv)
else()
  find_package(dd_opt CONFIG REQUIRED)
endif()

add_executable(dd_opt_consumer main.cpp)
target_link_libraries(dd_opt_consumer PRIVATE dd_opt::dd_opt)

if(DD_OPT_CONSUMER_COMPONENTS)
  add_executable(dd_opt_consumer_elastodynamics elastodynamics.cpp)
  target_link_libraries(dd_opt_consumer_elastodynamics PRIVATE dd_opt::elastodynamics dd_opt::mesh)
  add_executable(dd_opt_consumer_uv uv.cpp)
  target_link_libraries(dd_opt_consumer_uv PRIVATE dd_opt::uv)
endif()
