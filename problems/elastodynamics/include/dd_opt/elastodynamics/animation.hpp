#pragma once
/// @file
/// Animation scripts: which nodes are Dirichlet handles and how they move, step by step
/// (the original DOT code's `AnimScripter`). See docs/scene-format.md.
///
/// Contract with the time stepper (one script object per simulation):
///
///     Eigen::MatrixXd x = rest;                 // rest: rotated and rescaled (normalize_rest_positions)
///     auto script = AnimationScript::create(name, rest, options);
///     script.initialize(x);                     // x: initial positions (onepoint/random/scaleF/fall change them)
///     fixed = script.fixed_nodes();             // initial Dirichlet set → patterns, factorizations
///     for (k = 0; k < frames; ++k) {
///       x_n = x;                                // state at the start of step k (write output here)
///       if (script.step(x, h))                  // moves the handles of x to their step-(k+1) positions
///         fixed = script.fixed_nodes();         //   true: the Dirichlet set changed (RBP release): rebuild
///       x̃ = x_n + h v + h² g on free nodes;  warm start free nodes only;  solve with handles frozen;
///       v = (x − x_n) / h;
///     }
///
/// `step` is called exactly once per solved step, never after the last solve (the original also
/// moves the handles on its final, unsolved call).
/// The solver must not move fixed nodes; `step` writes the handles' prescribed positions
/// (computed from the handles' positions after `initialize`, their accumulated translation and
/// rotation), so the prescribed positions are met exactly and do not drift.

#include "dd_opt/core/types.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace dd_opt::elastodynamics {

/// The animation scripts of the original DOT code, by the names the original scripts use.
enum class ScriptKind {
  kNull,            ///< "null": node 0 pinned, nothing moves
  kScaleF,          ///< "scaleF": initial positions scaled by 1.5 about the origin, nothing fixed
  kHang,            ///< "hang": the highest-index node of each border slab pinned
  kStretch,         ///< "stretch": borders pulled apart at ±0.1 m/s
  kSquash,          ///< "squash": borders pushed together at ±0.03 m/s
  kStretchNSquash,  ///< "stretchnsquash" (SS): ±0.9 m/s, turning at x₀ − 0.8 / x₀ + 0.4
  kBend,            ///< "bend": borders rotate about z through their highest-index node, ∓0.05π rad/s
  kTwist,           ///< "twist": borders rotate about an x-parallel axis through the bbox centre, ∓0.1π rad/s
  kTwistNStretch,   ///< "twistnstretch": twist ∓0.1π plus stretch ±0.1 m/s
  kTwistNSNS,       ///< "twistnsns" (LTSS): twist ∓0.4π, ±1.2 m/s, turning at x₀ − 1.2 / x₀ + 0.4
  kTwistNSNSOld,    ///< "twistnsns_old" (TSS): twist ∓0.4π, ±0.9 m/s, turning at x₀ − 0.8 / x₀ + 0.4
  kRubberBandPull,  ///< "rubberBandPull" (RBP): y bands pulled apart, waist pulled in −x, released at x₀ − 5
  kOnePoint,        ///< "onepoint": every node starts at the bbox centre raised by half the height
  kRandom,          ///< "random": every coordinate uniform in [−0.5, 0.5] (seeded), node 0 moved to onepoint's spot
  kFall,            ///< "fall": lifted by half the bbox diagonal, nothing fixed
};

/// Every script name, in ScriptKind order.
std::span<const std::string_view> script_names();
/// The kind for an original script name (case-sensitive, as the original parser); nullopt if unknown.
std::optional<ScriptKind> parse_script_kind(std::string_view name);
std::string_view to_string(ScriptKind kind);
/// True for the scripts that rotate about x-parallel axes (twist, twistnstretch, twistnsns,
/// twistnsns_old); they are meaningless in 2D and rejected there.
bool script_requires_3d(ScriptKind kind);

/// A set of handle nodes that move rigidly together: translation `velocity`·h and rotation by
/// `angular_velocity`·h about the line through `center` along `axis`, every step.
struct HandleGroup {
  std::vector<Index> nodes;        ///< increasing node index
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s (z ignored in 2D)
  double angular_velocity = 0.0;   ///< rad/s, right-hand rule about `axis`
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     ///< unit axis (must be ±z in 2D)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    ///< a point on the rotation axis
  // State: accumulated since initialize().
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();    ///< accumulated translation
  double angle = 0.0;                                  ///< accumulated rotation (rad)
  Eigen::MatrixXd initial;         ///< |nodes| × d positions after initialize()
};

/// Options of AnimationScript::create.
struct AnimationOptions {
  /// Width of the border slabs as a fraction of the x-extent, as in the original; must be in
  /// (0, 0.5). Ignored by null, scaleF, rubberBandPull, onepoint, random and fall.
  double handle_ratio = 0.01;
  /// Seed of the `random` script (std::mt19937_64; the original used an unseeded RNG).
  std::uint64_t seed = 0;
  /// Explicit left/right borders, replacing the handle-ratio slabs (e.g. the 2D grid's first and
  /// last columns, bottom to top: GridMesh::left_column()/right_column()). Each list must be in
  /// the order the original uses (`back()` = the pivot of hang/bend, `front()` = the turning node).
  std::optional<std::pair<std::vector<Index>, std::vector<Index>>> borders = std::nullopt;
};

/// The Dirichlet handles of one simulation and their motion. See the file comment for the
/// call order. Copyable and movable; holds no reference to the positions it was built from.
class AnimationScript {
 public:
  /// Selects the handles on `rest_positions` (n × d, d = 2 or 3, already rotated/rescaled).
  /// Throws std::invalid_argument for an unknown name, d ∉ {2, 3}, a twist script in 2D, a
  /// handle_ratio outside (0, 0.5), invalid explicit borders, or an empty border / band.
  static AnimationScript create(std::string_view name, const Eigen::MatrixXd& rest_positions,
                                const AnimationOptions& options = {});
  static AnimationScript create(ScriptKind kind, const Eigen::MatrixXd& rest_positions,
                                const AnimationOptions& options = {});
  /// Convenience form of the brief's sketch; `dim` must equal rest_positions.cols().
  static AnimationScript create(std::string_view name, const Eigen::MatrixXd& rest_positions, double handle_ratio,
                                std::uint64_t seed, int dim);

  /// Turns `positions` (n × d; pass a copy of the rest positions) into the initial positions:
  /// onepoint, random, scaleF and fall change them, the others leave them as they are. Records
  /// the handles' initial positions and resets the motion state. Must be called before step().
  void initialize(Eigen::MatrixXd& positions);

  /// Moves the handle nodes of `positions` by one step of length `dt` (> 0), after first applying
  /// the turning / release checks on the pre-move positions, as the original does. Free nodes
  /// are not touched. Returns true when the fixed set changed in this call (only the
  /// rubberBandPull release does that); fixed_nodes() then returns the new set.
  bool step(Eigen::MatrixXd& positions, double dt);

  /// The current Dirichlet set, increasing node index, no duplicates.
  const std::vector<Index>& fixed_nodes() const { return fixed_; }
  /// fixed_nodes() as an n-long 0/1 mask.
  std::vector<char> fixed_mask() const;

  /// How many nodes are pinned only because the original Mesh constructor pins node 0 and this
  /// script does not clear it: 1 for null, onepoint and random, 0 otherwise.
  Index num_default_fixed_nodes() const;
  /// The fixed-node count the original uses in its CN target factor (n − n_fix)/n: always 1,
  /// whatever the script, because the CN is computed on the un-scripted mesh whose fixed set is
  /// {0}. Use this to reproduce the original's thresholds exactly.
  static constexpr Index kReferenceCnFixedNodes = 1;

  ScriptKind kind() const { return kind_; }
  int dimension() const { return dim_; }
  Index num_nodes() const { return n_; }
  /// Steps taken since initialize().
  int steps_taken() const { return steps_; }
  /// Number of velocity reversals so far (stretchnsquash, twistnsns, twistnsns_old).
  int turn_count() const { return turns_; }
  /// True once rubberBandPull has released its waist.
  bool released() const { return released_; }
  /// The border slabs as selected (empty for scripts that use none). back() = highest index.
  const std::vector<Index>& left_border() const { return left_; }
  const std::vector<Index>& right_border() const { return right_; }
  /// The moving/static handle groups (their union is fixed_nodes()).
  const std::vector<HandleGroup>& groups() const { return groups_; }
  /// The node whose x-coordinate drives the turning / release logic, or -1 if none.
  Index turning_node() const { return turning_node_; }

  /// Relative tolerance of the turning and release tests: a threshold counts as reached when the
  /// turning node is within `kTurnTolerance · |v_x| · dt` of it (so that e.g. LTSS turns after
  /// exactly 40 steps and RBP releases after exactly 80 steps at h = 0.025, instead of one step
  /// late through accumulated rounding; the original compares exactly).
  static constexpr double kTurnTolerance = 1e-6;

 private:
  AnimationScript() = default;
  void write_group(const HandleGroup& g, Eigen::MatrixXd& positions) const;
  void rebuild_fixed();

  ScriptKind kind_ = ScriptKind::kNull;
  int dim_ = 3;
  Index n_ = 0;
  std::uint64_t seed_ = 0;
  Eigen::MatrixXd rest_;                 // kept for initialize() (bbox, onepoint/random)
  std::vector<Index> left_, right_;
  std::vector<HandleGroup> groups_;
  std::vector<Index> fixed_;
  Index turning_node_ = -1;
  int turning_group_ = -1;
  double turn_x0_ = 0.0;                 // turning node's x after initialize()
  double turn_out_ = 0.0, turn_in_ = 0.0;  // thresholds x₀ − out, x₀ + in
  double release_distance_ = 0.0;        // rubberBandPull: release at x₀ − this
  int waist_group_ = -1;
  bool initialized_ = false;
  bool released_ = false;
  int steps_ = 0;
  int turns_ = 0;
};

}  // namespace dd_opt::elastodynamics
