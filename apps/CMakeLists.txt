# The dd_opt command-line tool.
find_package(CLI11 REQUIRED)
# bench_command's memory floor streams through the probe of bench/ (memory_bandwidth.hpp).
add_executable(dd_opt_cli dd_opt/main.cpp dd_opt/simulate_command.cpp dd_opt/bench_command.cpp dd_opt/bench_plots.cpp
  dd_opt/bench_floor.cpp dd_opt/deform_command.cpp dd_opt/uv_command.cpp "${PROJECT_SOURCE_DIR}/bench/memory_bandwidth.cpp")
target_include_directories(dd_opt_cli PRIVATE "${PROJECT_SOURCE_DIR}/bench")
# One translation unit (a unity build): the subcommands parse the same problem headers.
set_target_properties(dd_opt_cli PROPERTIES OUTPUT_NAME dd_opt UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
target_link_libraries(dd_opt_cli PRIVATE dd_opt::elastodynamics dd_opt::deform dd_opt::uv CLI11::CLI11 TBB::tbb)
target_compile_definitions(dd_opt_cli PRIVATE
  DD_OPT_DEFAULT_SCENE_DIR="${PROJECT_SOURCE_DIR}/scenes"
  DD_OPT_DEFAULT_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
if(TARGET dd_opt_render)
  target_link_libraries(dd_opt_cli PRIVATE dd_opt::render)
  target_compile_definitions(dd_opt_cli PRIVATE DD_OPT_HAVE_RENDER=1)
endif()
install(TARGETS dd_opt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
