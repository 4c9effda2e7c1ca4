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
