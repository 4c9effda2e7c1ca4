# The compiled parts of the generic library, static (cmake/dd_optLibrary.cmake). Except for
# dd_opt::json, their third-party dependencies are PRIVATE, so no header of theirs includes a
# CHOLMOD or METIS header (an installed static library still lists them as link-only
# dependencies).

# dd_opt::linear: SparseCholesky (CHOLMOD supernodal LLᵀ, Eigen SimplicialLDLT), PCG (Eigen), the BLAS
# thread-count guard (dlsym) and extreme eigenvalues (Spectra's Lanczos). Spectra is header-only,
# so once compiled nothing of it is left to link: BUILD_INTERFACE keeps it out of the installed
# package's dependencies.
dd_opt_add_library(linear
  SOURCES linear/sparse_cholesky.cpp linear/blas_threads.cpp linear/eigenvalues.cpp linear/krylov.cpp
  LINK dd_opt_core
  PRIVATE_LINK CHOLMOD::CHOLMOD ${CMAKE_DL_LIBS} $<BUILD_INTERFACE:Spectra::Spectra>)

# dd_opt::decomposition: the partitioners (METIS k-way); the decompositions and DOT built on them
# are header-only and use dd_opt::linear.
dd_opt_add_library(decomposition
  SOURCES decomposition/partitioner.cpp
  LINK dd_opt_core dd_opt_linear
  PRIVATE_LINK METIS::METIS)

# dd_opt::solvers: the generic methods of the registry (solvers/registry.hpp), every solver of the
# library compiled once for AnyObjective; a problem's MethodRegistry<P> runs them on a view of
# its objective instead of compiling them again for P.
dd_opt_add_library(solvers
  SOURCES solvers/generic_methods.cpp
  LINK dd_opt_core dd_opt_linear dd_opt_decomposition)

# dd_opt::json: the JSON forms of solve summaries and option records (solvers/summary_json.hpp).
# Its header declares functions returning nlohmann::json (nlohmann/json_fwd.hpp), so the JSON
# library is PUBLIC here; nothing else of the library includes it.
dd_opt_add_library(json
  SOURCES solvers/summary_json.cpp
  LINK dd_opt_core nlohmann_json::nlohmann_json)
