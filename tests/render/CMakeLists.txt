# tests for problems/render (the test reads PNGs back through libpng itself)
find_package(PNG REQUIRED)
dd_opt_add_test(test_render
  SOURCES
    test_image.cpp
    test_surface.cpp
    test_planar.cpp
    test_gif.cpp
    test_samples.cpp
    test_plot.cpp
  LIBS dd_opt_render PNG::PNG)
