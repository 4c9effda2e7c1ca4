#pragma once
// Internal to dd_opt_elastodynamics: the binary checkpoint format of Simulation::save_checkpoint /
// load_checkpoint. Layout (native byte order): the 8-byte magic "DDOPTCK1", int64 frame, int64
// node count, int64 dimension, then x, v and the last elastic displacement, each node count x
// dimension doubles. A method whose lagged factors outlive a time step (a refresh schedule
// other than every step) writes "DDOPTCK2" and appends their state: int64 solves on them,
// int64 iterations of the first and of the latest solve on them, then the point they were made
// at (node count x dimension doubles).

#include "dd_opt/core/types.hpp"
#include "dd_opt/initial_inverse/initial_inverse_hessian.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace dd_opt::elastodynamics::detail {

inline constexpr char kCheckpointMagic[8] = {'D', 'D', 'O', 'P', 'T', 'C', 'K', '1'};
inline constexpr char kCheckpointWithFactorsMagic[8] = {'D', 'D', 'O', 'P', 'T', 'C', 'K', '2'};

struct CheckpointState {
  int frame = 0;
  Eigen::VectorXd x, v, dx_elastic;
  LaggedFactorState lagged;  ///< empty point: none saved
};

/// The bytes of `state` for a mesh of `num_nodes` nodes in dimension `dim`.
std::string checkpoint_bytes(const CheckpointState& state, Index num_nodes, int dim);

/// Parses the bytes of a checkpoint for a mesh of `num_nodes` nodes in dimension `dim` whose
/// scene has `max_frame` frames. Throws std::runtime_error naming `name` for a wrong magic, a
/// different mesh, a frame outside [0, max_frame], a size that is not exactly the expected one,
/// lagged-factor counts out of range or inconsistent, or a non-finite value.
CheckpointState parse_checkpoint(std::string_view bytes, const std::string& name, Index num_nodes, int dim,
                                 int max_frame);
/// Reads the file at `path` and parses it with parse_checkpoint.
CheckpointState read_checkpoint(const std::filesystem::path& path, Index num_nodes, int dim, int max_frame);

}  // namespace dd_opt::elastodynamics::detail
