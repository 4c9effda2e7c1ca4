# Every dependency comes from the system (Debian packages); nothing is downloaded.
include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CHOLMOD REQUIRED)   # cmake/FindCHOLMOD.cmake
find_package(METIS REQUIRED)     # cmake/FindMETIS.cmake
