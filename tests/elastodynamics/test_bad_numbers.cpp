// Scenes whose numbers are each valid but whose derived quantities overflow or underflow are
// refused with an error naming the key; a solve that meets a non-finite value is never
// "converged", and `simulate` stops on it with a clear error, keeping the previous frame's outputs.
#include "scene_fixtures.hpp"

#include "dd_opt/elastodynamics/simulate.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <string>

using namespace dd_opt;
using namespace dd_opt::elastodynamics;
namespace fs = std::filesystem;

namespace {

Scene small_grid(const std::string& method = "pn") {
  Scene s = test_support::grid_scene("bend", method);
  s.mesh.grid_resolution = 20;
  s.time.frames = 2;
  s.output.obj = false;
  s.output.vtu = false;
  return s;
}

std::string creation_error(const Scene& scene) {
  try {
    test_support::make_simulation(scene);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("scene numbers whose derived quantities overflow or underflow are refused by key") {
  struct Case {
    const char* what;
    void (*set)(Scene&);
    const char* key;
    const char* why;
  };
  const Case cases[] = {
      {"E = 1e300", [](Scene& s) { s.material.young = 1e300; }, "/material/young = 1e+300", "||C||_F^2"},
      {"E = 1e300, nu near 0.5", [](Scene& s) { s.material.young = 1e300; s.material.poisson = 0.499999999999; },
       "/material/young = 1e+300 with /material/poisson = 0.499999999999", "the Lame parameters overflow"},
      {"E = 5e-324", [](Scene& s) { s.material.young = 5e-324; }, "/material/young = 5e-324", "||C||_F^2"},
      {"density 1e-320", [](Scene& s) { s.material.density = 1e-320; }, "/material/density = 1e-320",
       "underflows"},
      {"density 1e308 on size 1e100", [](Scene& s) { s.material.density = 1e308; s.size = 1e100; },
       "/material/density = 1e+308", "is not finite"},
      {"density 1e308", [](Scene& s) { s.material.density = 1e308; },
       "/material/density = 1e+308 with /size = 1 and /time/dt = 0.025",
       "the inertia energy scale density*size^2*(size/dt)^2/2 = inf"},
      {"size 1e100", [](Scene& s) { s.size = 1e100; }, "with /size = 1e+100 and /time/dt = 0.025",
       "the inertia energy scale density*size^2*(size/dt)^2/2 = inf"},
      {"size 1e-100", [](Scene& s) { s.size = 1e-100; }, "with /size = 1e-100 and /time/dt = 0.025",
       "(size/dt)^2/2 = 0 (the kinetic energy of the body moving its own size in one time step) underflows"},
      {"size 1e-155", [](Scene& s) { s.size = 1e-155; }, "/size = 1e-155",
       "the rest element areas underflow (they are at most size^2 = 1e-310"},
      {"density 1e-300 on size 1e-5", [](Scene& s) { s.material.density = 1e-300; s.size = 1e-5; },
       "/material/density = 1e-300 with /size = 1e-05", "density*size^2 = 1e-310 underflows"},
      {"dt 1e-80", [](Scene& s) { s.time.dt = 1e-80; }, "/time/dt = 1e-80", "h^4 = 1e-320 underflows"},
      {"dt 1e-100", [](Scene& s) { s.time.dt = 1e-100; }, "/time/dt = 1e-100", "h^4"},
      {"dt 1e100", [](Scene& s) { s.time.dt = 1e100; }, "/time/dt = 1e+100", "h^4"},
      {"size 1e300", [](Scene& s) { s.size = 1e300; }, "/size = 1e+300", "rest element"},
      {"size 1e-300", [](Scene& s) { s.size = 1e-300; }, "/size = 1e-300", "rest element"},
      {"cn 1e300", [](Scene& s) { s.tolerance.cn = 1e300; }, "/tolerance/cn = 1e+300",
       "the characteristic-norm gradient target is inf"},
      {"per-step tolerance 1e-300", [](Scene& s) { s.tolerance.per_step = {1e-5, 1e-300}; },
       "/tolerance/per_step/1 = 1e-300", "the characteristic-norm gradient target is 0"},
  };
  for (const Case& c : cases) {
    const std::string what = c.what;
    CAPTURE(what);
    Scene s = small_grid();
    c.set(s);
    const std::string error = creation_error(s);
    CHECK(error.find(c.key) != std::string::npos);
    CHECK(error.find(c.why) != std::string::npos);
  }
  // The same on a 3D mesh read from a file.
  Scene bunny = test_support::bunny_scene("null", "pn");
  bunny.material.young = 1e300;
  CHECK(creation_error(bunny).find("/material/young = 1e+300") != std::string::npos);
  bunny = test_support::bunny_scene("null", "pn");
  bunny.material.density = 1e308;
  CHECK(creation_error(bunny).find("/material/density = 1e+308 with /size = 1 and /time/dt") != std::string::npos);
  CHECK(creation_error(bunny).find("density*size^3*(size/dt)^2/2 = inf") != std::string::npos);
}

TEST_CASE("the derived scales are checked by Scene::validate, before any mesh is read, and are bounds, not caps") {
  Scene s;
  s.mesh.path = "not_read.msh";  // 3D; validation_errors() reads no file
  REQUIRE(s.validation_errors().empty());
  auto errors_of = [](const Scene& t) {
    std::string all;
    for (const auto& e : t.validation_errors()) all += e + "\n";
    return all;
  };
  Scene t = s;
  t.material.density = 1e308;  // used to end every frame line_search_failed (exit 2)
  CHECK(errors_of(t) ==
        "/material/density = 1e+308 with /size = 1 and /time/dt = 0.025: the inertia energy scale "
        "density*size^3*(size/dt)^2/2 = inf (the kinetic energy of the body moving its own size in one time step) "
        "overflows\n");
  t = s;
  t.size = 1e100;  // likewise
  CHECK(errors_of(t).find("/material/density = 1000 with /size = 1e+100 and /time/dt = 0.025: the inertia energy "
                          "scale density*size^3*(size/dt)^2/2 = inf") == 0);
  t = s;
  t.size = 1e103;  // size^3 = inf
  CHECK(errors_of(t) ==
        "/size = 1e+103: the rest element volumes overflow (they are at most size^3 = inf, the mesh being rescaled "
        "so that its largest extent is /size)\n");
  t = s;
  t.time.dt = 1e-78;
  CHECK(errors_of(t).find("/time/dt = 1e-78: h^4 = 1e-312 underflows") == 0);
  t = s;
  t.time.dt = 2e77;
  CHECK(errors_of(t).find("/time/dt = 2e+77: h^4 = inf overflows") == 0);
  // One message per cause: a size that overflows is not reported again through the masses.
  t = s;
  t.size = 1e200;
  t.material.density = 1e200;
  CHECK(t.validation_errors().size() == 1);
  // Invalid inputs are reported as such, not through their derived scales.
  t = s;
  t.size = -1;
  t.time.dt = 0;
  CHECK(t.validation_errors().size() == 2);
  // Extreme but representable scenes pass; whether they converge is the solve's status.
  for (auto set : {+[](Scene& x) { x.material.density = 1e300; }, +[](Scene& x) { x.size = 1e60; },
                   +[](Scene& x) { x.size = 1e-40; }, +[](Scene& x) { x.time.dt = 1e-70; },
                   +[](Scene& x) { x.time.dt = 1e70; }, +[](Scene& x) { x.material.density = 1e-290; }}) {
    t = s;
    set(t);
    CHECK(t.validation_errors().empty());
  }
}

TEST_CASE("every method ends a time step whose energy overflows as non-finite, and simulate stops") {
  for (const char* method :
       {"dot", "pn", "lbfgs-pd", "lbfgs-h", "lbfgs-hi", "lbfgs-jh", "gsdd", "aqp", "lbfgs", "admm-pd", "admm-dd"}) {
    CAPTURE(method);
    Scene s = small_grid(method);
    s.gravity.vector = {0.0, -1e308, 0.0};  // valid, finite; x̃ is finite, the energy at it is not
    auto sim = test_support::make_simulation(s);
    const FrameRecord r = sim->step();
    CHECK(r.termination == "non_finite_value");
    CHECK_FALSE(r.converged);
    CHECK(sim->last_summary().message.find("not finite") != std::string::npos);
  }
  const fs::path dir = fs::temp_directory_path() / "dd_opt_test_bad_numbers";
  fs::remove_all(dir);
  Scene s = small_grid("dot");
  s.gravity.vector = {0.0, -1e308, 0.0};
  s.output.dir = dir.string();
  SimulateOptions options;
  CHECK_THROWS_WITH_AS(simulate(s, options),
                       doctest::Contains("frame 1 of 2: the dot solve hit a non-finite value (the energy at the "
                                         "starting point is not finite (inf))"),
                       std::runtime_error);
  CHECK_FALSE(fs::exists(dir / "checkpoint.bin"));  // nothing of the failed frame is written
  fs::remove_all(dir);
}
