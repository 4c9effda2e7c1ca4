#pragma once
/// @file
/// Backward-Euler elastodynamics on tetrahedra (3D) or triangles (2D).
///
/// Each time step minimizes the incremental potential scaled by h², as the original DOT code does,
///
///     E(x) = ½ Σᵢ mᵢ ‖xᵢ − x̃ᵢ‖² + h² Σₑ Vₑ Ψ(Fₑ(x)),      x̃ = xⁿ + h vⁿ + h² g,
///
/// with lumped masses mᵢ, rest volumes Vₑ = |det Dₘ|/d!, Fixed Corotational or Stable
/// Neo-Hookean Ψ, and the animation script's handles as fixed DOFs. The minimization uses any
/// method of the library's registry (DOT, PN, L-BFGS-H, L-BFGS-PD, L-BFGS-JH, L-BFGS) or of
/// the two registered here (ADMM-PD, ADMM-DD) and stops on DOT's characteristic-norm target
/// ‖∇E‖ ≤ tol · h² · ‖∂²Ψ/∂F²(I)‖_F · ‖l‖ · √((n − 1)/n), l_v the summed measure of the facets
/// opposite node v on the rest mesh.

#include "dd_opt/elastodynamics/animation.hpp"
#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/solvers/solve_book.hpp"
#include "dd_opt/solvers/summary.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace dd_opt::elastodynamics {


/// What one time step did.
struct FrameRecord {
  int frame = 0;              ///< the frame this step produced (1-based)
  int iterations = 0;
  bool converged = false;
  double grad_norm = 0.0;     ///< final ‖∇E‖₂
  double target = 0.0;        ///< CN target on ‖∇E‖₂
  double time_s = 0.0;        ///< wall time of the solve (warm start to velocity update)
  long long line_search_evaluations = 0;
  /// The time-step objective's evaluations during the solve: energy only, energy and gradient,
  /// energy, gradient and Hessian; −1 when unknown (a frame read back from a summary.json
  /// written without them).
  long long value_evaluations = 0, gradient_evaluations = 0, hessian_evaluations = 0;
  long long factor_entries = 0;  ///< SolverSummary::factor_entries of the solve; −1 when unknown
  long long krylov_iterations = 0;  ///< SolverSummary::krylov_iterations of the solve (PCG steps)
  std::string termination;
  PhaseTimes phases;
};

/// One simulation: a mesh, a material, a script, a method. Create with `Simulation::create`.
class Simulation {
 public:
  virtual ~Simulation() = default;

  /// Builds the simulation of `scene` on `rest_mesh` (n × d rest positions, m × (d+1)
  /// elements), already in file units: the scene's rotation and rescaling are applied here.
  /// @throws SceneError / std::invalid_argument for inconsistent input.
  static std::unique_ptr<Simulation> create(const Scene& scene, Eigen::MatrixXd rest_positions,
                                            Eigen::MatrixXi elements);

  /// Advances one time step.
  virtual FrameRecord step() = 0;

  /// Called after every iteration of every following step's solve with the iteration's record
  /// and the current positions (node-major); `CallbackResult::kAbort` ends that step's solve
  /// there (the step still finishes: its record says user_abort). Empty: none. Setting the
  /// first callback or removing the last rebuilds the method (its factorizations); replacing
  /// one by another does not.
  virtual void set_iteration_callback(IterationCallback callback) = 0;

  /// Frames computed so far (0 before the first step).
  virtual int frame() const = 0;
  virtual int dimension() const = 0;
  virtual Index num_nodes() const = 0;
  virtual Index num_elements() const = 0;
  /// Bytes of per-element data an evaluation of the elastic energy reads per element
  /// (isotropic::SimplexEnergy::element_data_bytes).
  virtual std::size_t element_data_bytes() const = 0;
  /// Entries of the lower triangle of the time-step objective's Hessian pattern.
  virtual long long hessian_entries() const = 0;
  virtual const std::string& method() const = 0;
  /// Current positions, n × d.
  virtual Eigen::MatrixXd positions() const = 0;
  virtual const Eigen::MatrixXi& elements() const = 0;
  /// Current velocities, node-major (n·d).
  virtual const Eigen::VectorXd& velocities() const = 0;
  /// The summary of the last step's solve.
  virtual const SolverSummary& last_summary() const = 0;
  /// Subdomain of every element for decomposing methods (empty otherwise).
  virtual std::vector<int> element_subdomains() const = 0;
  virtual Index num_fixed_nodes() const = 0;
  /// Σ mᵢ vᵢ (linear momentum), for tests.
  virtual Eigen::VectorXd linear_momentum() const = 0;

  /// Writes the state after the current frame (binary, bit-exact), with the method's lagged
  /// factors where they outlive the frame (a refresh schedule other than every step: the
  /// point they were made at and how long they have served).
  virtual void save_checkpoint(const std::filesystem::path& path) const = 0;
  /// Restores a state written by `save_checkpoint` of the same scene; the animation script is
  /// replayed to the same frame so the handles and their state match exactly, and saved lagged
  /// factors are refactorized at their point, so the following frames are those of the saved run.
  virtual void load_checkpoint(const std::filesystem::path& path) = 0;
};

}  // namespace dd_opt::elastodynamics
