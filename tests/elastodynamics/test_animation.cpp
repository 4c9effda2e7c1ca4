// Animation scripts: handle selection, motion, turning and release logic.
#include "dd_opt/elastodynamics/animation.hpp"
#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/mesh/geometry.hpp"

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using namespace dd_opt::elastodynamics;
using dd_opt::Index;

namespace {

constexpr double kPi = std::numbers::pi;

/// A box lattice of nx × ny × nz nodes spanning [0, lx] × [0, ly] × [0, lz], x fastest.
Eigen::MatrixXd lattice(int nx, int ny, int nz, double lx, double ly, double lz) {
  Eigen::MatrixXd X(nx * ny * nz, 3);
  int v = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i, ++v)
        X.row(v) << lx * i / (nx - 1), ly * j / (ny - 1), (nz > 1 ? lz * k / (nz - 1) : 0.0);
  return X;
}

/// Node block of a DOT .msh file (gmsh 4.0: `$Nodes`, `1 N`, one entity line, N lines `id x y z`).
Eigen::MatrixXd read_msh40_nodes(const fs::path& p) {
  std::ifstream in(p);
  REQUIRE_MESSAGE(in.good(), "cannot open " << p.string());
  std::string line;
  while (std::getline(in, line) && line.rfind("$Nodes", 0) != 0) {
  }
  long blocks = 0, n = 0;
  in >> blocks >> n;
  std::getline(in, line);
  std::getline(in, line);  // entity header
  Eigen::MatrixXd X(n, 3);
  for (long i = 0; i < n; ++i) {
    long id = 0;
    in >> id >> X(i, 0) >> X(i, 1) >> X(i, 2);
  }
  REQUIRE(in.good());
  return X;
}

Eigen::Vector3d rotate_about(const Eigen::Vector3d& p, const Eigen::Vector3d& axis, const Eigen::Vector3d& c,
                             double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()) * (p - c) + c;
}

/// Indices of the calls (0-based) whose move of the turning node has the opposite x-direction of
/// the previous call's move.
std::vector<int> flip_calls(AnimationScript& s, Eigen::MatrixXd& x, double h, int steps) {
  std::vector<int> flips;
  const Index t = s.turning_node();
  double prev_dx = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double before = x(t, 0);
    s.step(x, h);
    const double dx = x(t, 0) - before;
    if (k > 0 && dx * prev_dx < 0) flips.push_back(k);
    prev_dx = dx;
  }
  return flips;
}

}  // namespace

TEST_CASE("script names") {
  CHECK(script_names().size() == 15);
  for (auto name : script_names()) {
    auto kind = parse_script_kind(name);
    REQUIRE(kind.has_value());
    CHECK(to_string(*kind) == name);
  }
  CHECK(parse_script_kind("twistnsns_old") == ScriptKind::kTwistNSNSOld);
  CHECK(parse_script_kind("rubberBandPull") == ScriptKind::kRubberBandPull);
  CHECK(!parse_script_kind("Twist"));
  CHECK(script_requires_3d(ScriptKind::kTwistNSNS));
  CHECK(!script_requires_3d(ScriptKind::kBend));
}

TEST_CASE("border slabs: x < xmin + r dx (left), x > xmax - r dx (right), increasing index") {
  // Synthetic "bunny-like" point set with x-coordinates placed around the slab limits (x in [0, 2]).
  const std::vector<double> xs = {1.0, 0.0, 1.985, 0.019, 0.021, 2.0, 1.979, 0.5, 1.981, 0.001, 1.5};
  Eigen::MatrixXd X(static_cast<Eigen::Index>(xs.size()), 3);
  for (std::size_t i = 0; i < xs.size(); ++i) X.row(static_cast<Eigen::Index>(i)) << xs[i], 0.1 * i, 0.3 * (i % 3);
  const auto [left, right] = dd_opt::mesh::select_border_slabs(X, 0.01);  // limits 0.02 and 1.98
  CHECK(left == std::vector<Index>{1, 3, 9});
  CHECK(right == std::vector<Index>{2, 5, 8});
  const auto [l2, r2] = dd_opt::mesh::select_border_slabs(X, 0.3);  // limits 0.6 and 1.4
  CHECK(l2 == std::vector<Index>{1, 3, 4, 7, 9});
  CHECK(r2 == std::vector<Index>{2, 5, 6, 8, 10});

  const AnimationScript s = AnimationScript::create("stretch", X, {.handle_ratio = 0.01});
  CHECK(s.left_border() == left);
  CHECK(s.right_border() == right);
  CHECK(s.fixed_nodes() == std::vector<Index>{1, 2, 3, 5, 8, 9});
  CHECK(s.turning_node() == -1);
}

TEST_CASE("border-slab handle counts on the shared meshes equal the original DOT code's") {
  const fs::path tet = fs::path(DD_OPT_SHARED_DATA_DIR) / "tet";
  REQUIRE_MESSAGE(fs::is_directory(tet), "shared data missing: " << tet.string() << " (DD_OPT_SHARED_DATA_DIR)");
  struct Case {
    const char* mesh;
    double ratio;
    std::optional<Rotation> rotation;
    std::size_t left, right;
  };
  const Case cases[] = {{"bar17K.msh", 0.01, std::nullopt, 505, 502},
                        {"bunny5K.msh", 0.01, std::nullopt, 14, 9},
                        {"horse7K.msh", 0.01, std::nullopt, 5, 30},
                        {"kingkong18K.msh", 0.01, std::nullopt, 33, 25},
                        {"monkey18K.msh", 0.02, Rotation{{0, 1, 0}, 40.0}, 30, 39}};
  for (const auto& c : cases) {
    CAPTURE(c.mesh);
    Eigen::MatrixXd X = read_msh40_nodes(tet / c.mesh);
    normalize_rest_positions(X, c.rotation, 1.0);
    CHECK((X.colwise().maxCoeff() - X.colwise().minCoeff()).maxCoeff() == doctest::Approx(1.0));
    const AnimationScript s = AnimationScript::create("twistnsns_old", X, {.handle_ratio = c.ratio});
    CHECK(s.left_border().size() == c.left);
    CHECK(s.right_border().size() == c.right);
    CHECK(s.fixed_nodes().size() == c.left + c.right);
  }
}

TEST_CASE("2D grid: borders are the first and last columns, hang pins the top corners") {
  const GridMesh g = make_grid_mesh(1000, 1.0);
  AnimationOptions o;
  o.borders = std::make_pair(g.left_column(), g.right_column());
  AnimationScript hang = AnimationScript::create("hang", g.nodes, o);
  CHECK(hang.fixed_nodes() == std::vector<Index>{22 * 23, 23 * 23 - 1});
  CHECK(hang.num_default_fixed_nodes() == 0);
  // The ratio rule selects the same columns on the grid.
  const AnimationScript by_ratio = AnimationScript::create("stretch", g.nodes);
  CHECK(by_ratio.left_border() == g.left_column());
  CHECK(by_ratio.right_border() == g.right_column());
  // Static: nothing moves.
  Eigen::MatrixXd x = g.nodes;
  hang.initialize(x);
  const Eigen::MatrixXd x0 = x;
  for (int k = 0; k < 10; ++k) CHECK(!hang.step(x, 0.025));
  CHECK(x == x0);
  // Explicit borders are checked.
  o.borders->first.push_back(100000);
  CHECK_THROWS_AS(AnimationScript::create("hang", g.nodes, o), std::invalid_argument);
}

TEST_CASE("stretch / squash: handles translate by v h per step, exactly, free nodes untouched") {
  const Eigen::MatrixXd X = lattice(11, 3, 3, 1.0, 0.25, 0.25);
  for (const std::pair<const char*, double>& c : {std::pair{"stretch", 0.1}, {"squash", -0.03}}) {
    // Named variables, not structured bindings: clang 14 cannot capture bindings in CAPTURE's lambda.
    const char* name = c.first;
    const double v = c.second;
    CAPTURE(name);
    AnimationScript s = AnimationScript::create(name, X);
    CHECK(s.left_border().size() == 9);
    CHECK(s.right_border().size() == 9);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    auto mask = s.fixed_mask();
    for (Index i = 0; i < x.rows(); ++i)
      if (!mask[static_cast<std::size_t>(i)]) x.row(i).array() += 7.0;  // "solver" moves free nodes
    const Eigen::MatrixXd before = x;
    const double h = 0.025;
    for (int k = 1; k <= 40; ++k) {
      CHECK(!s.step(x, h));
      for (Index i : s.left_border()) {
        CHECK(x(i, 0) == doctest::Approx(X(i, 0) - v * h * k).epsilon(1e-13));
        CHECK(x(i, 1) == X(i, 1));
        CHECK(x(i, 2) == X(i, 2));
      }
      for (Index i : s.right_border()) CHECK(x(i, 0) == doctest::Approx(X(i, 0) + v * h * k).epsilon(1e-13));
    }
    for (Index i = 0; i < x.rows(); ++i)
      if (!mask[static_cast<std::size_t>(i)]) CHECK(x.row(i) == before.row(i));
    CHECK(s.steps_taken() == 40);
    CHECK(s.num_default_fixed_nodes() == 0);
  }
}

TEST_CASE("twist rotates each border rigidly by omega h per step about the x-parallel bbox-centre axis") {
  const Eigen::MatrixXd X = lattice(11, 3, 3, 1.0, 0.25, 0.25);
  const Eigen::Vector3d centre(0.5, 0.125, 0.125);
  for (const std::tuple<const char*, double, double>& c :
       {std::tuple{"twist", 0.1 * kPi, 0.0}, {"twistnstretch", 0.1 * kPi, 0.1}}) {
    // Named variables, not structured bindings: clang 14 cannot capture bindings in CAPTURE's lambda.
    const char* name = std::get<0>(c);
    const double omega = std::get<1>(c), v = std::get<2>(c);
    CAPTURE(name);
    AnimationScript s = AnimationScript::create(name, X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    const double h = 0.025;
    for (int k = 1; k <= 100; ++k) {
      s.step(x, h);
      for (int side = 0; side < 2; ++side) {
        const double sign = side == 0 ? -1.0 : 1.0;
        for (Index i : side == 0 ? s.left_border() : s.right_border()) {
          Eigen::Vector3d expect = rotate_about(X.row(i).transpose(), Eigen::Vector3d::UnitX(), centre, sign * omega * h * k);
          expect.x() += sign * v * h * k;
          CHECK((x.row(i).transpose() - expect).norm() < 1e-12);
        }
      }
    }
    // Rigid: distances within a border are preserved.
    const auto& L = s.left_border();
    CHECK((x.row(L.front()) - x.row(L.back())).norm() == doctest::Approx((X.row(L.front()) - X.row(L.back())).norm()));
  }
  // TSS: the two ends turn at ±0.4π rad/s, relative 0.8π rad/s (4 turns in 10 s).
  AnimationScript tss = AnimationScript::create("twistnsns_old", X);
  CHECK(tss.groups()[0].angular_velocity == doctest::Approx(-0.4 * kPi));
  CHECK(tss.groups()[1].angular_velocity == doctest::Approx(0.4 * kPi));
  CHECK(tss.groups()[0].axis == Eigen::Vector3d::UnitX());
  CHECK((tss.groups()[0].center - centre).norm() < 1e-15);
}

TEST_CASE("turning timelines: TSS, SS (0.9 m/s, -0.8/+0.4) and LTSS (1.2 m/s, -1.2/+0.4)") {
  const Eigen::MatrixXd X = lattice(11, 3, 3, 1.0, 0.25, 0.25);
  const double h = 0.025;
  {
    // TSS: 0.8 m out needs ceil(0.8/0.0225) = 36 moves; then 54 moves to reach x0 + 0.4 (at +0.405),
    // then 54 back (to -0.81), ...
    AnimationScript s = AnimationScript::create("twistnsns_old", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    const Index t = s.turning_node();
    CHECK(t == s.left_border().front());
    const double x0 = X(t, 0);
    Eigen::MatrixXd probe = x;
    AnimationScript copy = s;
    for (int k = 0; k < 36; ++k) copy.step(probe, h);
    CHECK(probe(t, 0) == doctest::Approx(x0 - 0.81));
    CHECK(copy.turn_count() == 0);
    CHECK(flip_calls(s, x, h, 400) == std::vector<int>{36, 90, 144, 198, 252, 306, 360});
    CHECK(s.turn_count() == 7);
    // The right handle mirrors the left one.
    const Index r = s.right_border().front();
    CHECK(x(r, 0) - X(r, 0) == doctest::Approx(-(x(t, 0) - x0)));
  }
  {
    AnimationScript s = AnimationScript::create("stretchnsquash", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    CHECK(flip_calls(s, x, h, 200) == std::vector<int>{36, 90, 144, 198});
  }
  {
    // LTSS: 1.2 m at 0.03 m/step is exactly 40 moves; back 1.6 m needs 54 (to +0.42); then 1.62 m
    // down to exactly x0 - 1.2 in 54 moves again. Flips at exact threshold hits rely on the tolerance.
    AnimationScript s = AnimationScript::create("twistnsns", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    CHECK(flip_calls(s, x, h, 300) == std::vector<int>{40, 94, 148, 202, 256});
  }
}

TEST_CASE("bend: the pivots stay put, the rest of each border rotates about z through its pivot") {
  const Eigen::MatrixXd X = lattice(11, 4, 2, 1.0, 0.3, 0.1);
  AnimationScript s = AnimationScript::create("bend", X);
  Eigen::MatrixXd x = X;
  s.initialize(x);
  const Index lp = s.left_border().back(), rp = s.right_border().back();
  const double h = 0.025;
  for (int k = 0; k < 20; ++k) s.step(x, h);
  CHECK(x.row(lp) == X.row(lp));
  CHECK(x.row(rp) == X.row(rp));
  for (Index i : s.left_border()) {
    const Eigen::Vector3d e =
        rotate_about(X.row(i).transpose(), Eigen::Vector3d::UnitZ(), X.row(lp).transpose(), -0.05 * kPi * h * 20);
    CHECK((x.row(i).transpose() - e).norm() < 1e-12);
  }
  CHECK(s.fixed_nodes().size() == s.left_border().size() + s.right_border().size());
  // 2D bend on the grid works (rotation about z is in-plane).
  const GridMesh g = make_grid_mesh(200, 1.0);
  AnimationScript b2 = AnimationScript::create("bend", g.nodes);
  Eigen::MatrixXd y = g.nodes;
  b2.initialize(y);
  b2.step(y, 0.1);
  const Index p = b2.left_border().back(), q = b2.left_border().front();
  CHECK(y.row(p) == g.nodes.row(p));
  CHECK((y.row(q) - y.row(p)).norm() == doctest::Approx((g.nodes.row(q) - g.nodes.row(p)).norm()));
}

TEST_CASE("rubberBandPull: releases the waist at the predicted step and reports the fixed-set change") {
  // y spacing 0.025: bottom band y = 0, top band y = 1, waist y = 0.5 (strictly inside all limits).
  const Eigen::MatrixXd X = lattice(3, 41, 2, 0.4, 1.0, 0.2);
  for (const std::pair<double, int>& c : {std::pair{0.025, 80}, {0.01, 200}}) {
    // Named variables, not structured bindings: clang 14 cannot capture bindings in CAPTURE's lambda.
    const double h = c.first;
    const int release_call = c.second;
    CAPTURE(h);
    AnimationScript s = AnimationScript::create("rubberBandPull", X, {.handle_ratio = 0.3});  // ratio ignored
    Eigen::MatrixXd x = X;
    s.initialize(x);
    REQUIRE(s.groups().size() == 3);
    const std::vector<Index> waist = s.groups()[0].nodes, bottom = s.groups()[1].nodes, top = s.groups()[2].nodes;
    CHECK(waist.size() == 6);
    CHECK(bottom.size() == 6);
    CHECK(top.size() == 6);
    CHECK(s.turning_node() == waist.front());
    CHECK(s.fixed_nodes().size() == 18);
    int changes = 0, changed_at = -1;
    for (int k = 0; k < release_call + 20; ++k) {
      if (k == release_call) {
        // Pre-move position of the turning node is x0 - 5 (2.5 m/s for 2 s).
        CHECK(x(waist.front(), 0) == doctest::Approx(X(waist.front(), 0) - 5.0));
      }
      Eigen::MatrixXd before = x;
      if (s.step(x, h)) {
        ++changes;
        changed_at = k;
      }
      if (k >= release_call) {
        for (Index i : waist) CHECK(x.row(i) == before.row(i));  // free: not moved by the script
        for (Index i : top) CHECK(x.row(i) == before.row(i));    // stopped, still fixed
      }
    }
    CHECK(changes == 1);
    CHECK(changed_at == release_call);
    CHECK(s.released());
    std::vector<Index> expect = bottom;
    expect.insert(expect.end(), top.begin(), top.end());
    std::sort(expect.begin(), expect.end());
    CHECK(s.fixed_nodes() == expect);
    for (Index i : top) CHECK(x(i, 1) == doctest::Approx(X(i, 1) + 0.2 * h * release_call));
    for (Index i : bottom) CHECK(x(i, 1) == doctest::Approx(X(i, 1) - 0.2 * h * release_call));
    // Re-initialising restarts the script.
    Eigen::MatrixXd x2 = X;
    s.initialize(x2);
    CHECK(!s.released());
    CHECK(s.fixed_nodes().size() == 18);
  }
}

TEST_CASE("random is deterministic for a seed, onepoint, fall, scaleF, null") {
  const Eigen::MatrixXd X = lattice(5, 4, 3, 1.0, 0.6, 0.4);
  const Eigen::Vector3d raised(0.5, 0.6, 0.2);  // bbox centre + half height = (cx, ymax, cz)
  auto run = [&](std::uint64_t seed) {
    AnimationScript s = AnimationScript::create("random", X, {.seed = seed});
    Eigen::MatrixXd x = X;
    s.initialize(x);
    return x;
  };
  const Eigen::MatrixXd a = run(42), b = run(42), c = run(43);
  CHECK(a == b);
  CHECK(a != c);
  CHECK((a.row(0).transpose() - raised).norm() < 1e-15);
  const Eigen::RowVectorXd spread = a.colwise().maxCoeff() - a.colwise().minCoeff();
  CHECK(spread.maxCoeff() <= 1.0);
  CHECK(spread.minCoeff() > 0.5);  // 60 samples per coordinate fill most of [-0.5, 0.5]
  {
    AnimationScript s = AnimationScript::create("random", X, {.seed = 42});
    Eigen::MatrixXd x = X;
    s.initialize(x);
    CHECK(s.fixed_nodes() == std::vector<Index>{0});
    CHECK(s.num_default_fixed_nodes() == 1);
    const Eigen::MatrixXd x0 = x;
    s.step(x, 0.025);
    CHECK(x == x0);
  }
  {
    AnimationScript s = AnimationScript::create("onepoint", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    for (Index i = 0; i < x.rows(); ++i) CHECK((x.row(i).transpose() - raised).norm() < 1e-15);
    CHECK(s.fixed_nodes() == std::vector<Index>{0});
    CHECK(s.num_default_fixed_nodes() == 1);
  }
  {
    AnimationScript s = AnimationScript::create("fall", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    const double lift = 0.5 * std::sqrt(1.0 + 0.36 + 0.16);
    CHECK((x.col(1).array() - X.col(1).array() - lift).abs().maxCoeff() < 1e-15);
    CHECK(s.fixed_nodes().empty());
    CHECK(s.num_default_fixed_nodes() == 0);
  }
  {
    AnimationScript s = AnimationScript::create("scaleF", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    CHECK(x == 1.5 * X);
    CHECK(s.fixed_nodes().empty());
  }
  {
    AnimationScript s = AnimationScript::create("null", X);
    Eigen::MatrixXd x = X;
    s.initialize(x);
    CHECK(x == X);
    CHECK(s.fixed_nodes() == std::vector<Index>{0});
    CHECK(s.num_default_fixed_nodes() == 1);
    CHECK(AnimationScript::kReferenceCnFixedNodes == 1);
  }
}

TEST_CASE("animation script errors") {
  const Eigen::MatrixXd X = lattice(5, 3, 2, 1.0, 0.5, 0.2);
  const GridMesh g = make_grid_mesh(100, 1.0);
  CHECK_THROWS_AS(AnimationScript::create("wiggle", X), std::invalid_argument);
  CHECK_THROWS_AS(AnimationScript::create("twist", g.nodes), std::invalid_argument);
  CHECK_THROWS_AS(AnimationScript::create("stretch", X, {.handle_ratio = 0.6}), std::invalid_argument);
  CHECK_NOTHROW(AnimationScript::create("null", X, {.handle_ratio = 0.6}));  // ignored there
  CHECK_THROWS_AS(AnimationScript::create("stretch", X, 0.01, 0, 2), std::invalid_argument);  // dim mismatch
  CHECK_NOTHROW(AnimationScript::create("stretch", X, 0.01, 0, 3));
  Eigen::MatrixXd flat = X;
  flat.col(0).setZero();
  CHECK_THROWS_AS(AnimationScript::create("stretch", flat), std::invalid_argument);  // empty slabs
  AnimationScript s = AnimationScript::create("stretch", X);
  Eigen::MatrixXd x = X;
  CHECK_THROWS_AS(s.step(x, 0.025), std::invalid_argument);  // before initialize
  s.initialize(x);
  CHECK_THROWS_AS(s.step(x, 0.0), std::invalid_argument);
  Eigen::MatrixXd wrong(3, 3);
  CHECK_THROWS_AS(s.step(wrong, 0.025), std::invalid_argument);
}
