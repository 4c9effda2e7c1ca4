# A project outside dd_opt's tree, as a user writes it: it finds the installed package and links
# the exported target. Configured, built and run by ../run_consumer.cmake (ctest "install:consumer").
cmake_minimum_required(VERSION 3.22)
project(dd_opt_consumer LANGUAGES CXX)

find_package(dd_opt CONFIG REQUIRED)

add_executable(dd_opt_consumer main.cpp)
target_link_libraries(dd_opt_consumer PRIVATE dd_opt::dd_opt)
