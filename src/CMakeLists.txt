# The compiled parts of the generic library. Both are static; their third-party dependencies are
# PRIVATE, so no header of theirs includes a CHOLMOD or METIS header (an installed static library
# still lists them as link-only dependencies).

# dd_opt::linear: SparseCholesky (CHOLMOD supernodal LLᵀ, Eigen SimplicialLDLT) and the BLAS
# thread-count guard (dlsym).
add_library(dd_opt_linear STATIC
  linear/sparse_cholesky.cpp
  linear/blas_threads.cpp)
add_library(dd_opt::linear ALIAS dd_opt_linear)
set_target_properties(dd_opt_linear PROPERTIES EXPORT_NAME linear)
target_link_libraries(dd_opt_linear PUBLIC dd_opt_core PRIVATE CHOLMOD::CHOLMOD ${CMAKE_DL_LIBS})

# dd_opt::decomposition: the partitioners (METIS k-way); the decompositions and DOT built on them
# are header-only and use dd_opt::linear.
add_library(dd_opt_decomposition STATIC
  decomposition/partitioner.cpp)
add_library(dd_opt::decomposition ALIAS dd_opt_decomposition)
set_target_properties(dd_opt_decomposition PROPERTIES EXPORT_NAME decomposition)
target_link_libraries(dd_opt_decomposition PUBLIC dd_opt_core dd_opt_linear PRIVATE METIS::METIS)

foreach(t dd_opt_linear dd_opt_decomposition)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${t} PRIVATE -Wall -Wextra)
  endif()
endforeach()
