# problems/render: a small headless software renderer for pictures of results.
#   RGB8 images and PNG output (libpng), z-buffered shaded surfaces (flat / Gouraud, optional
#   wireframe, per-face colours, checkerboard textures from UVs), filled planar meshes, side-by-side
#   composition and an animated GIF writer. Everything runs on the CPU; nothing needs a display.
find_package(PNG REQUIRED)

add_library(dd_opt_render STATIC
  src/colors.cpp
  src/gif.cpp
  src/image.cpp
  src/planar.cpp
  src/plot.cpp
  src/png.cpp
  src/raster.cpp
  src/surface.cpp)
add_library(dd_opt::render ALIAS dd_opt_render)
set_target_properties(dd_opt_render PROPERTIES EXPORT_NAME render)  # installed as dd_opt::render (cmake/dd_optInstall.cmake)
target_include_directories(dd_opt_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(dd_opt_render PUBLIC dd_opt::core PRIVATE PNG::PNG)
target_compile_features(dd_opt_render PUBLIC cxx_std_20)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(dd_opt_render PRIVATE -Wall -Wextra)
endif()

# Micro-benchmark (built, never run by the tests): ms per 800x600 frame of a ~20K-triangle torus.
if(DD_OPT_BUILD_BENCH)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE dd_opt_render)
endif()
