# Every dependency comes from the system (Debian packages); nothing is downloaded.
include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CHOLMOD REQUIRED)   # cmake/FindCHOLMOD.cmake
find_package(METIS REQUIRED)     # cmake/FindMETIS.cmake
find_package(Spectra 1.0 REQUIRED)  # header-only, used privately by dd_opt::linear
if(DD_OPT_WITH_PYTHON AND NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's interpreter, for which the install script installs NumPy and pytest (a python3
  # earlier on PATH, such as a pyenv shim, may lack them).
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
