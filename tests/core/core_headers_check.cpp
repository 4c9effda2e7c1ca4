// Compiled against dd_opt::core alone (no linear, decomposition or nlohmann_json on the include or
// link line; tests/core/CMakeLists.txt): every core header must compile on its own dependencies, and
// none may pull in a header of the compiled parts' private dependencies. The headers of
// decomposition/, initial_inverse/, linear/ and solvers/ (dd_opt::decomposition, dd_opt::linear, dd_opt::solvers;
// they link no more than those at the end) are checked the same way. The one header that names
// the JSON library, solvers/summary_json.hpp (dd_opt::json), is left out on purpose.
#include "dd_opt/assembly/element_coloring.hpp"
#include "dd_opt/assembly/element_objective.hpp"
#include "dd_opt/core/option_record.hpp"
#include "dd_opt/core/timing.hpp"
#include "dd_opt/core/types.hpp"
#include "dd_opt/diff/auto_element_energy.hpp"
#include "dd_opt/diff/dual.hpp"
#include "dd_opt/diff/finite_difference.hpp"
#include "dd_opt/diff/psd_projection.hpp"
#include "dd_opt/energy/element_energy.hpp"
#include "dd_opt/energy/nodal_quadratic.hpp"
#include "dd_opt/line_search/backtracking.hpp"
#include "dd_opt/objective/any_objective.hpp"
#include "dd_opt/objective/objective.hpp"
#include "dd_opt/parallel/shared_memory_backend.hpp"
#include "dd_opt/parallel/subdomain_backend.hpp"
#include "dd_opt/stopping/characteristic_norm.hpp"
#include "dd_opt/decomposition/decomposition.hpp"
#include "dd_opt/decomposition/partitioner.hpp"
#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/initial_inverse/incomplete_cholesky_inverse.hpp"
#include "dd_opt/initial_inverse/initial_inverse_hessian.hpp"
#include "dd_opt/linear/shifted_factorization.hpp"
#include "dd_opt/linear/blas_threads.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/linear/sparse_cholesky.hpp"
#include "dd_opt/solvers/aqp.hpp"
#include "dd_opt/solvers/bcqn.hpp"
#include "dd_opt/solvers/bcqn_settings.hpp"
#include "dd_opt/solvers/descent_loop.hpp"
#include "dd_opt/solvers/gsdd.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "dd_opt/solvers/projected_newton.hpp"
#include "dd_opt/solvers/registry.hpp"
#include "dd_opt/solvers/solve_book.hpp"
#include "dd_opt/solvers/summary.hpp"

#if defined(METIS_VER_MAJOR) || defined(IDXTYPEWIDTH)
#error "a dd_opt::core / decomposition header includes <metis.h>"
#endif
#if defined(CHOLMOD_MAIN_VERSION) || defined(EIGEN_CHOLMODSUPPORT_MODULE_H)
#error "a dd_opt::core / linear header includes CHOLMOD"
#endif
#if defined(NLOHMANN_JSON_VERSION_MAJOR) || defined(INCLUDE_NLOHMANN_JSON_HPP_) || defined(INCLUDE_NLOHMANN_JSON_FWD_HPP_)
#error "a dd_opt::core header includes nlohmann/json"
#endif
#if defined(SPECTRA_SYM_EIGS_SOLVER_H)
#error "a dd_opt::linear header includes Spectra"
#endif
#if defined(RTLD_DEFAULT)
#error "a dd_opt::core / linear header includes <dlfcn.h>"
#endif

int dd_opt_core_headers_check() { return static_cast<int>(sizeof(dd_opt::ElementIncidence)); }
