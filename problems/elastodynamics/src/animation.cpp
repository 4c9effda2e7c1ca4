#include "dd_opt/elastodynamics/animation.hpp"
#include "dd_opt/mesh/geometry.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace dd_opt::elastodynamics {

namespace {

constexpr std::string_view kNames[] = {"null",          "scaleF",         "hang",      "stretch", "squash",
                                       "stretchnsquash", "bend",          "twist",     "twistnstretch",
                                       "twistnsns",      "twistnsns_old", "rubberBandPull", "onepoint",
                                       "random",         "fall"};
static_assert(std::size(kNames) == static_cast<std::size_t>(ScriptKind::kFall) + 1);

constexpr double kPi = std::numbers::pi;

[[noreturn]] void fail(ScriptKind kind, const std::string& message) {
  throw std::invalid_argument("animation script \"" + std::string(to_string(kind)) + "\": " + message);
}

Eigen::Vector3d row3(const Eigen::MatrixXd& X, Index i) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (Eigen::Index k = 0; k < X.cols(); ++k) p[k] = X(i, k);
  return p;
}

Eigen::Vector3d bbox_lo(const Eigen::MatrixXd& X) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v.head(X.cols()) = X.colwise().minCoeff().transpose();
  return v;
}

Eigen::Vector3d bbox_hi(const Eigen::MatrixXd& X) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v.head(X.cols()) = X.colwise().maxCoeff().transpose();
  return v;
}

/// Prescribed position of the i-th node of a group under its accumulated motion.
Eigen::Vector3d prescribed(const HandleGroup& g, std::size_t i) {
  Eigen::Vector3d p = row3(g.initial, static_cast<Index>(i));
  if (g.angle != 0.0) p = Eigen::AngleAxisd(g.angle, g.axis) * (p - g.center) + g.center;
  return p + g.offset;
}

}  // namespace

std::span<const std::string_view> script_names() { return kNames; }

std::optional<ScriptKind> parse_script_kind(std::string_view name) {
  for (std::size_t i = 0; i < std::size(kNames); ++i)
    if (kNames[i] == name) return static_cast<ScriptKind>(i);
  return std::nullopt;
}

std::string_view to_string(ScriptKind kind) { return kNames[static_cast<std::size_t>(kind)]; }

bool script_requires_3d(ScriptKind kind) {
  return kind == ScriptKind::kTwist || kind == ScriptKind::kTwistNStretch || kind == ScriptKind::kTwistNSNS ||
         kind == ScriptKind::kTwistNSNSOld;
}

AnimationScript AnimationScript::create(std::string_view name, const Eigen::MatrixXd& rest,
                                        const AnimationOptions& options) {
  auto kind = parse_script_kind(name);
  if (!kind) {
    std::string known;
    for (auto n : kNames) known += (known.empty() ? "" : ", ") + std::string(n);
    throw std::invalid_argument("unknown animation script \"" + std::string(name) + "\" (known: " + known + ")");
  }
  return create(*kind, rest, options);
}

AnimationScript AnimationScript::create(std::string_view name, const Eigen::MatrixXd& rest, double handle_ratio,
                                        std::uint64_t seed, int dim) {
  if (dim != rest.cols())
    throw std::invalid_argument("animation script: dim (" + std::to_string(dim) +
                                ") does not match the positions' columns (" + std::to_string(rest.cols()) + ")");
  AnimationOptions o;
  o.handle_ratio = handle_ratio;
  o.seed = seed;
  return create(name, rest, o);
}

AnimationScript AnimationScript::create(ScriptKind kind, const Eigen::MatrixXd& rest,
                                        const AnimationOptions& options) {
  AnimationScript s;
  s.kind_ = kind;
  s.dim_ = static_cast<int>(rest.cols());
  s.n_ = static_cast<Index>(rest.rows());
  s.seed_ = options.seed;
  if (s.dim_ != 2 && s.dim_ != 3) fail(kind, "positions must have 2 or 3 columns");
  if (s.n_ < 1) fail(kind, "no nodes");
  if (!rest.allFinite()) fail(kind, "rest positions are not finite");
  if (s.dim_ == 2 && script_requires_3d(kind)) fail(kind, "rotates about x and needs 3D positions");
  s.rest_ = rest;

  const Eigen::Vector3d lo = bbox_lo(rest), hi = bbox_hi(rest);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);

  const bool uses_borders = kind == ScriptKind::kHang || kind == ScriptKind::kStretch ||
                            kind == ScriptKind::kSquash || kind == ScriptKind::kStretchNSquash ||
                            kind == ScriptKind::kBend || script_requires_3d(kind);
  if (uses_borders) {
    if (options.borders) {
      s.left_ = options.borders->first;
      s.right_ = options.borders->second;
      for (const auto* list : {&s.left_, &s.right_})
        for (Index v : *list)
          if (v < 0 || v >= s.n_) fail(kind, "explicit border node " + std::to_string(v) + " is out of range");
    } else {
      const double r = options.handle_ratio;
      if (!(r > 0.0 && r < 0.5)) fail(kind, "handle_ratio must be in (0, 0.5), got " + std::to_string(r));
      std::tie(s.left_, s.right_) = mesh::select_border_slabs(rest, r);
    }
    if (s.left_.empty() || s.right_.empty()) fail(kind, "a border slab is empty (is the x-extent zero?)");
  }

  auto group = [&](std::vector<Index> nodes, double vx, double omega = 0.0) {
    HandleGroup g;
    g.nodes = std::move(nodes);
    g.velocity = Eigen::Vector3d(vx, 0.0, 0.0);
    g.angular_velocity = omega;
    return g;
  };
  auto twist_group = [&](std::vector<Index> nodes, double vx, double omega) {
    HandleGroup g = group(std::move(nodes), vx, omega);
    g.axis = Eigen::Vector3d::UnitX();
    g.center = centre;
    return g;
  };
  auto set_turning = [&](double out, double in) {
    s.turning_group_ = 0;  // the left group is always pushed first
    s.turning_node_ = s.left_.front();
    s.turn_out_ = out;
    s.turn_in_ = in;
  };

  switch (kind) {
    case ScriptKind::kNull:
    case ScriptKind::kOnePoint:
    case ScriptKind::kRandom: s.groups_.push_back(group({0}, 0.0)); break;
    case ScriptKind::kScaleF:
    case ScriptKind::kFall: break;
    case ScriptKind::kHang: {
      std::vector<Index> pins{s.left_.back(), s.right_.back()};
      std::sort(pins.begin(), pins.end());
      pins.erase(std::unique(pins.begin(), pins.end()), pins.end());
      s.groups_.push_back(group(pins, 0.0));
      break;
    }
    case ScriptKind::kStretch:
      s.groups_.push_back(group(s.left_, -0.1));
      s.groups_.push_back(group(s.right_, 0.1));
      break;
    case ScriptKind::kSquash:
      s.groups_.push_back(group(s.left_, 0.03));
      s.groups_.push_back(group(s.right_, -0.03));
      break;
    case ScriptKind::kStretchNSquash:
      s.groups_.push_back(group(s.left_, -0.9));
      s.groups_.push_back(group(s.right_, 0.9));
      set_turning(0.8, 0.4);
      break;
    case ScriptKind::kBend: {
      // Pivots: the highest-index node of each slab, as in the original; they stay fixed.
      const double omega[2] = {-0.05 * kPi, 0.05 * kPi};
      const std::vector<Index>* borders[2] = {&s.left_, &s.right_};
      for (int b = 0; b < 2; ++b) {
        std::vector<Index> moving(borders[b]->begin(), borders[b]->end() - 1);
        if (moving.empty()) continue;
        HandleGroup g = group(std::move(moving), 0.0, omega[b]);
        g.axis = Eigen::Vector3d::UnitZ();
        g.center = row3(rest, borders[b]->back());
        s.groups_.push_back(std::move(g));
      }
      std::vector<Index> pins{s.left_.back(), s.right_.back()};
      std::sort(pins.begin(), pins.end());
      s.groups_.push_back(group(pins, 0.0));
      break;
    }
    case ScriptKind::kTwist:
      s.groups_.push_back(twist_group(s.left_, 0.0, -0.1 * kPi));
      s.groups_.push_back(twist_group(s.right_, 0.0, 0.1 * kPi));
      break;
    case ScriptKind::kTwistNStretch:
      s.groups_.push_back(twist_group(s.left_, -0.1, -0.1 * kPi));
      s.groups_.push_back(twist_group(s.right_, 0.1, 0.1 * kPi));
      break;
    case ScriptKind::kTwistNSNS:
      s.groups_.push_back(twist_group(s.left_, -1.2, -0.4 * kPi));
      s.groups_.push_back(twist_group(s.right_, 1.2, 0.4 * kPi));
      set_turning(1.2, 0.4);
      break;
    case ScriptKind::kTwistNSNSOld:
      s.groups_.push_back(twist_group(s.left_, -0.9, -0.4 * kPi));
      s.groups_.push_back(twist_group(s.right_, 0.9, 0.4 * kPi));
      set_turning(0.8, 0.4);
      break;
    case ScriptKind::kRubberBandPull: {
      const double ry = hi.y() - lo.y();
      if (!(ry > 0.0)) fail(kind, "the y-extent is zero");
      std::vector<Index> bottom, top, waist;
      for (Index i = 0; i < s.n_; ++i) {
        const double y = rest(i, 1);
        if (y < lo.y() + 0.02 * ry) bottom.push_back(i);
        else if (y > hi.y() - 0.02 * ry) top.push_back(i);
        else if (y > lo.y() + 0.48 * ry && y < hi.y() - 0.48 * ry) waist.push_back(i);
      }
      if (bottom.empty() || top.empty() || waist.empty()) fail(kind, "a band (bottom, top or waist) is empty");
      HandleGroup w = group(waist, -2.5);
      HandleGroup b = group(bottom, 0.0);
      b.velocity = Eigen::Vector3d(0.0, -0.2, 0.0);
      HandleGroup t = group(top, 0.0);
      t.velocity = Eigen::Vector3d(0.0, 0.2, 0.0);
      s.groups_.push_back(std::move(w));
      s.groups_.push_back(std::move(b));
      s.groups_.push_back(std::move(t));
      s.waist_group_ = 0;
      s.turning_node_ = waist.front();
      s.release_distance_ = 5.0;
      break;
    }
  }
  s.rebuild_fixed();
  return s;
}

void AnimationScript::rebuild_fixed() {
  fixed_.clear();
  for (const auto& g : groups_) fixed_.insert(fixed_.end(), g.nodes.begin(), g.nodes.end());
  std::sort(fixed_.begin(), fixed_.end());
  fixed_.erase(std::unique(fixed_.begin(), fixed_.end()), fixed_.end());
}

std::vector<char> AnimationScript::fixed_mask() const {
  std::vector<char> m(static_cast<std::size_t>(n_), 0);
  for (Index v : fixed_) m[static_cast<std::size_t>(v)] = 1;
  return m;
}

Index AnimationScript::num_default_fixed_nodes() const {
  return (kind_ == ScriptKind::kNull || kind_ == ScriptKind::kOnePoint || kind_ == ScriptKind::kRandom) ? 1 : 0;
}

void AnimationScript::initialize(Eigen::MatrixXd& positions) {
  if (positions.rows() != n_ || positions.cols() != dim_)
    fail(kind_, "initialize: positions must be " + std::to_string(n_) + " x " + std::to_string(dim_));
  // Re-initialisation restarts from the script as created.
  if (initialized_ || released_) {
    AnimationOptions o;
    o.seed = seed_;
    o.borders = std::make_pair(left_, right_);
    *this = create(kind_, rest_, o);
  }
  const Eigen::Vector3d lo = bbox_lo(rest_), hi = bbox_hi(rest_);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  Eigen::Vector3d raised = centre;
  raised.y() += 0.5 * (hi.y() - lo.y());

  switch (kind_) {
    case ScriptKind::kOnePoint:
      for (Index i = 0; i < n_; ++i) positions.row(i) = raised.head(dim_).transpose();
      break;
    case ScriptKind::kRandom: {
      std::mt19937_64 rng(seed_);
      for (Index i = 0; i < n_; ++i)
        for (int k = 0; k < dim_; ++k) positions(i, k) = static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5;
      const Eigen::RowVectorXd shift = raised.head(dim_).transpose() - positions.row(0);
      positions.rowwise() += shift;
      break;
    }
    case ScriptKind::kScaleF: positions *= 1.5; break;
    case ScriptKind::kFall: positions.col(1).array() += 0.5 * (hi - lo).norm(); break;
    default: break;
  }

  for (auto& g : groups_) {
    g.initial.resize(static_cast<Eigen::Index>(g.nodes.size()), dim_);
    for (std::size_t i = 0; i < g.nodes.size(); ++i) g.initial.row(static_cast<Eigen::Index>(i)) = positions.row(g.nodes[i]);
    g.offset.setZero();
    g.angle = 0.0;
  }
  if (turning_node_ >= 0) turn_x0_ = positions(turning_node_, 0);
  steps_ = 0;
  turns_ = 0;
  released_ = false;
  initialized_ = true;
}

void AnimationScript::write_group(const HandleGroup& g, Eigen::MatrixXd& positions) const {
  for (std::size_t i = 0; i < g.nodes.size(); ++i) {
    const Eigen::Vector3d p = prescribed(g, i);
    for (int k = 0; k < dim_; ++k) positions(g.nodes[i], k) = p[k];
  }
}

bool AnimationScript::step(Eigen::MatrixXd& positions, double dt) {
  if (!initialized_) fail(kind_, "step() called before initialize()");
  if (!(dt > 0.0) || !std::isfinite(dt)) fail(kind_, "step: dt must be > 0");
  if (positions.rows() != n_ || positions.cols() != dim_)
    fail(kind_, "step: positions must be " + std::to_string(n_) + " x " + std::to_string(dim_));

  bool changed = false;
  // Turning (SS / TSS / LTSS): checked on the pre-move position; all x-velocities flip.
  if (turning_group_ >= 0) {
    const HandleGroup& tg = groups_[static_cast<std::size_t>(turning_group_)];
    const auto it = std::find(tg.nodes.begin(), tg.nodes.end(), turning_node_);
    const double x = prescribed(tg, static_cast<std::size_t>(it - tg.nodes.begin())).x();
    const double vx = tg.velocity.x();
    const double tol = kTurnTolerance * std::abs(vx) * dt;
    if ((vx < 0.0 && x <= turn_x0_ - turn_out_ + tol) || (vx > 0.0 && x >= turn_x0_ + turn_in_ - tol)) {
      for (auto& g : groups_) g.velocity.x() = -g.velocity.x();
      ++turns_;
    }
  }
  // Release (RBP): waist nodes become free, the bands stop (and stay fixed).
  if (waist_group_ >= 0 && !released_) {
    const HandleGroup& wg = groups_[static_cast<std::size_t>(waist_group_)];
    const auto it = std::find(wg.nodes.begin(), wg.nodes.end(), turning_node_);
    const double x = prescribed(wg, static_cast<std::size_t>(it - wg.nodes.begin())).x();
    const double tol = kTurnTolerance * std::abs(wg.velocity.x()) * dt;
    if (x <= turn_x0_ - release_distance_ + tol) {
      groups_.erase(groups_.begin() + waist_group_);
      waist_group_ = -1;
      for (auto& g : groups_) g.velocity.setZero();
      released_ = true;
      rebuild_fixed();
      changed = true;
    }
  }
  for (auto& g : groups_) {
    g.offset += g.velocity * dt;
    g.angle += g.angular_velocity * dt;
    write_group(g, positions);
  }
  ++steps_;
  return changed;
}

}  // namespace dd_opt::elastodynamics
