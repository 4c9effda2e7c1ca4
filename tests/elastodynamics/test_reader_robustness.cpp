// Regression tests for inputs the reader fuzzers (fuzz/) found: each must be a clear error
// naming the file, never a crash, an uncaught exception or an endless loop.
#include "scene_fixtures.hpp"

#include "dd_opt/elastodynamics/dot_script.hpp"
#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

namespace fs = std::filesystem;
using namespace dd_opt::elastodynamics;

namespace {

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

TEST_CASE("JSON scene: a number too large for a double is a SceneError naming the file") {
  // nlohmann::json reports it as out_of_range.406, not as a parse_error; it used to escape.
  for (const char* text : {R"({"size": 1e999})", R"({"material": {"young": -8e22222222222}})"}) {
    CAPTURE(text);
    CHECK_THROWS_AS(scene_from_json_text(text, "big.json"), SceneError);
    const std::string msg = error_of([&] { scene_from_json_text(text, "big.json"); });
    CHECK(msg.find("big.json: JSON number out of range") == 0);
  }
}

TEST_CASE("checkpoint: a corrupt frame count, size or value is an error, not an endless replay") {
  const Scene scene = test_support::grid_scene("stretch", "pn");
  auto sim = test_support::make_simulation(scene);
  const fs::path dir = fs::temp_directory_path() / "dd_opt_test_checkpoint_robustness";
  fs::create_directories(dir);
  const fs::path good = dir / "good.ckpt", bad = dir / "bad.ckpt";
  sim->step();
  sim->save_checkpoint(good);
  const std::string bytes = slurp(good);
  REQUIRE(bytes.size() > 32);

  auto with_frame = [&](std::int64_t frame) {
    std::string b = bytes;
    std::memcpy(b.data() + 8, &frame, sizeof frame);
    return b;
  };
  auto load = [&](const std::string& b) {
    spit(bad, b);
    auto fresh = test_support::make_simulation(scene);
    return error_of([&] { fresh->load_checkpoint(bad); });
  };
  // The frame is replayed step by step: 2^62 used to loop (practically) forever, a negative one
  // or one past INT_MAX to be truncated.
  for (std::int64_t frame : {std::int64_t{1} << 62, std::int64_t{-1}, std::int64_t{scene.time.frames} + 1}) {
    CAPTURE(frame);
    CHECK(load(with_frame(frame)).find("is outside the scene's frames 0.." + std::to_string(scene.time.frames)) !=
          std::string::npos);
  }
  CHECK(load(bytes + "x").find("1 unexpected bytes after the checkpoint's data") != std::string::npos);
  CHECK(load(bytes.substr(0, bytes.size() - 1)).find("truncated checkpoint") != std::string::npos);
  std::string nan_x = bytes;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(nan_x.data() + 32 + sizeof(double) * 3, &nan, sizeof nan);
  CHECK(load(nan_x).find("non-finite position of node 1") != std::string::npos);
  // The good file still loads (frame 1).
  auto fresh = test_support::make_simulation(scene);
  fresh->load_checkpoint(good);
  CHECK(fresh->frame() == 1);
  fs::remove_all(dir);
}

TEST_CASE("checkpoint with lagged factors: written only when they outlive the step, corrupt counts and values are errors") {
  Scene scene = test_support::grid_scene("stretch", "dot");
  const fs::path dir = fs::temp_directory_path() / "dd_opt_test_checkpoint_factors";
  fs::create_directories(dir);
  const fs::path every = dir / "every.ckpt", kept = dir / "kept.ckpt", bad = dir / "bad.ckpt";
  scene.solver.refresh_period = 1;
  auto sim = test_support::make_simulation(scene);
  sim->step();
  sim->save_checkpoint(every);
  CHECK(slurp(every).substr(0, 8) == "DDOPTCK1");  // refreshed at the next step anyway: no factors saved
  scene.solver.refresh_period = 3;
  sim = test_support::make_simulation(scene);
  sim->step();
  sim->save_checkpoint(kept);
  const std::string bytes = slurp(kept);
  REQUIRE(bytes.substr(0, 8) == "DDOPTCK2");
  const std::size_t n = static_cast<std::size_t>(sim->num_nodes()) * 2;
  const std::size_t counts_at = 32 + 3 * n * sizeof(double);
  REQUIRE(bytes.size() == counts_at + 24 + n * sizeof(double));
  std::int64_t counts[3];
  std::memcpy(counts, bytes.data() + counts_at, sizeof counts);
  CHECK(counts[0] == 1);  // one step on the factors
  CHECK(counts[1] >= 0);  // its iterations, the first's and the latest's
  CHECK(counts[2] == counts[1]);
  auto load = [&](const std::string& b) {
    spit(bad, b);
    auto fresh = test_support::make_simulation(scene);
    return error_of([&] { fresh->load_checkpoint(bad); });
  };
  // Each count out of range, and an iteration count of a solve whose partner says none ended.
  for (const auto& [at, value] : {std::pair{0, std::int64_t{-1}}, std::pair{0, std::int64_t{1} << 40},
                                  std::pair{1, std::int64_t{-2}}, std::pair{2, std::int64_t{1} << 33},
                                  std::pair{2, std::int64_t{-1}}}) {
    // Named copies, not the bindings: clang 14 cannot capture bindings in CAPTURE's lambda.
    const int count = at;
    const std::int64_t written = value;
    CAPTURE(count);
    CAPTURE(written);
    std::string b = bytes;
    std::memcpy(b.data() + counts_at + at * sizeof(std::int64_t), &value, sizeof value);
    CHECK(load(b).find("the lagged factors' counts in the checkpoint") != std::string::npos);
  }
  CHECK(load(bytes.substr(0, bytes.size() - 1)).find("truncated checkpoint") != std::string::npos);
  CHECK(load(bytes + "x").find("1 unexpected bytes after the checkpoint's data") != std::string::npos);
  std::string nan_point = bytes;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(nan_point.data() + counts_at + 24 + 2 * sizeof(double), &nan, sizeof nan);
  CHECK(load(nan_point).find("non-finite lagged-factor point of node 1") != std::string::npos);
  auto fresh = test_support::make_simulation(scene);
  fresh->load_checkpoint(kept);
  CHECK(fresh->frame() == 1);
  fs::remove_all(dir);
}

TEST_CASE("a duration of more than INT_MAX time steps is a SceneError naming the line or key") {
  // frames_from_duration's std::invalid_argument used to escape both readers.
  const std::string script = "time 1e300 0.025\nshape grid\n";
  CHECK_THROWS_AS(import_dot_script_text(script, "long_DOT.txt", "."), SceneError);
  CHECK(error_of([&] { import_dot_script_text(script, "long_DOT.txt", "."); })
            .find("long_DOT.txt:1: time: duration 1e300 / dt 0.025 is more than 2147483647 frames") == 0);
  const std::string json = R"({"mesh": {"grid": {"resolution": 100}}, "time": {"dt": 1e-300, "duration": 1e10}})";
  CHECK_THROWS_AS(scene_from_json_text(json, "long.json"), SceneError);
  CHECK(error_of([&] { scene_from_json_text(json, "long.json"); }) ==
        "long.json: \"/time/duration\" = 1e+10 with \"/time/dt\" = 1e-300 is more than 2147483647 frames");
}
