# problems/render: a small headless software renderer for pictures of results.
#   RGB8 images and PNG output (libpng), z-buffered shaded surfaces (flat / Gouraud, optional
#   wireframe, per-face colours, checkerboard textures from UVs), filled planar meshes, side-by-side
#   composition and an animated GIF writer. Everything runs on the CPU; nothing needs a display.
find_package(PNG REQUIRED)

dd_opt_add_library(render
  SOURCES
    src/colors.cpp
    src/gif.cpp
    src/image.cpp
    src/planar.cpp
    src/plot.cpp
    src/png.cpp
    src/raster.cpp
    src/surface.cpp
  LINK dd_opt::core
  PRIVATE_LINK PNG::PNG)

# Micro-benchmark (built, never run by the tests): ms per 800x600 frame of a ~20K-triangle torus.
if(DD_OPT_BUILD_BENCH)
  add_executable(bench_render bench_render.cpp)
  target_link_libraries(bench_render PRIVATE dd_opt_render)
endif()
