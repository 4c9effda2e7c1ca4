# Configured by ../run_consumer.cmake, which expects it to FAIL: asking the installed dd_opt for a
# component it does not have must stop find_package with a message naming that component.
cmake_minimum_required(VERSION 3.22)
project(dd_opt_unknown_component LANGUAGES NONE)
find_package(dd_opt CONFIG REQUIRED COMPONENTS uv nonsense)
