#pragma once
/// @file
/// Runs a scene frame by frame and writes its outputs:
///
///     OUT/scene.json            the effective scene
///     OUT/frames/NNNN.obj       boundary surface of each written frame (2D: the whole mesh, z = 0)
///     OUT/frames/NNNN.vtu       volume mesh with velocity and subdomain labels (when enabled)
///     OUT/frames.pvd            ParaView series of the VTU files
///     OUT/iterations.csv        one row per solver iteration of every frame
///     OUT/checkpoint.bin        the state after the last finished frame (for --resume)
///     OUT/summary.json          per-frame records and totals, rewritten after every frame
///
/// Every file is replaced atomically (mesh::write_file_atomic), the checkpoint last of a frame's
/// files, so a run killed at any moment loses nothing already finished and leaves no file
/// half-written; `resume` continues from the checkpoint bit-identically (for the same thread
/// count), dropping what iterations.csv, summary.json and frames.pvd hold beyond its frame. A
/// file that cannot be written throws (the message names it and the system's reason) and leaves
/// the last checkpoint intact.

#include "dd_opt/elastodynamics/scene.hpp"
#include "dd_opt/elastodynamics/simulation.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace dd_opt::elastodynamics {

struct SimulateOptions {
  std::filesystem::path out_dir;       ///< overrides scene.output.dir when not empty
  std::optional<int> frames;           ///< overrides scene.time.frames
  std::optional<std::string> method;   ///< overrides scene.solver.method
  bool resume = false;                 ///< continue from OUT/checkpoint.bin
  int threads = 0;                     ///< recorded in the summary (the caller sets TBB's limit)
  /// Called after the initial state (frame 0, no record) is set up and after every frame.
  std::function<void(const Simulation&, const FrameRecord*, int total_frames)> on_frame;
  /// Called once with the first and the last frame's positions for pictures (optional).
  std::function<void(const Simulation&, const std::filesystem::path& out_dir, bool last)> on_picture;
};

struct SimulateResult {
  std::filesystem::path out_dir;
  nlohmann::json summary;              ///< the content of summary.json
  std::vector<FrameRecord> frames;     ///< every frame, including resumed ones
};

/// A frame's record as summary.json holds it: frame, iterations, converged, grad_norm, target,
/// time_s, termination, line_search_evaluations, and time_split_s (gradient, hessian,
/// factorization, direction, line_search).
nlohmann::json to_json(const FrameRecord& record);

/// Loads the scene's mesh: the procedural grid, or the file (MSH, TetGen, planar OBJ).
void load_scene_mesh(const Scene& scene, Eigen::MatrixXd& rest, Eigen::MatrixXi& elements);

SimulateResult simulate(Scene scene, const SimulateOptions& options);

}  // namespace dd_opt::elastodynamics
