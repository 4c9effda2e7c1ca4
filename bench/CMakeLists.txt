# benchmarks
# dd_opt_memory_bandwidth: the bandwidth probe of `dd_opt bench`'s memory floor
# (memory_bandwidth.hpp) over a range of working sets, to see the machine's cache levels.
add_executable(dd_opt_memory_bandwidth memory_bandwidth_main.cpp memory_bandwidth.cpp)
target_link_libraries(dd_opt_memory_bandwidth PRIVATE Eigen3::Eigen)
