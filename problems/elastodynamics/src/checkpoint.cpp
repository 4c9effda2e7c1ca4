#include "checkpoint.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

namespace dd_opt::elastodynamics::detail {

namespace {
void append(std::string& bytes, const Eigen::VectorXd& v) {
  bytes.append(reinterpret_cast<const char*>(v.data()), static_cast<std::size_t>(v.size()) * sizeof(double));
}
}  // namespace

std::string checkpoint_bytes(const CheckpointState& state, Index num_nodes, int dim) {
  const bool factors = state.lagged.point.size() > 0;
  std::string bytes(factors ? kCheckpointWithFactorsMagic : kCheckpointMagic, sizeof kCheckpointMagic);
  const std::int64_t header[3] = {state.frame, num_nodes, dim};
  bytes.append(reinterpret_cast<const char*>(header), sizeof header);
  for (const Eigen::VectorXd* v : {&state.x, &state.v, &state.dx_elastic}) append(bytes, *v);
  if (factors) {
    const std::int64_t counts[3] = {state.lagged.solves, state.lagged.first_iterations, state.lagged.last_iterations};
    bytes.append(reinterpret_cast<const char*>(counts), sizeof counts);
    append(bytes, state.lagged.point);
  }
  return bytes;
}

CheckpointState parse_checkpoint(std::string_view bytes, const std::string& name, Index num_nodes, int dim,
                                 int max_frame) {
  std::int64_t header[3];
  constexpr std::size_t kHeaderBytes = sizeof kCheckpointMagic + sizeof header;
  const bool factors =
      bytes.size() >= kHeaderBytes &&
      std::memcmp(bytes.data(), kCheckpointWithFactorsMagic, sizeof kCheckpointWithFactorsMagic) == 0;
  if (bytes.size() < kHeaderBytes ||
      (!factors && std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0))
    throw std::runtime_error(name + ": not a dd_opt checkpoint");
  std::memcpy(header, bytes.data() + sizeof kCheckpointMagic, sizeof header);
  if (header[1] != num_nodes || header[2] != dim)
    throw std::runtime_error(name + ": checkpoint of a mesh with " + std::to_string(header[1]) + " nodes in " +
                             std::to_string(header[2]) + "D, this scene has " + std::to_string(num_nodes) + " in " +
                             std::to_string(dim) + "D");
  // The frame is replayed step by step on load: a corrupt count must not become a (near) endless loop.
  if (header[0] < 0 || header[0] > max_frame)
    throw std::runtime_error(name + ": checkpoint frame " + std::to_string(header[0]) +
                             " is outside the scene's frames 0.." + std::to_string(max_frame));
  const std::size_t n = static_cast<std::size_t>(num_nodes) * static_cast<std::size_t>(dim);
  std::int64_t counts[3];
  const std::size_t expected =
      kHeaderBytes + 3 * n * sizeof(double) + (factors ? sizeof counts + n * sizeof(double) : 0);
  if (bytes.size() < expected) throw std::runtime_error(name + ": truncated checkpoint");
  if (bytes.size() > expected)
    throw std::runtime_error(name + ": " + std::to_string(bytes.size() - expected) +
                             " unexpected bytes after the checkpoint's data");
  CheckpointState state;
  state.frame = static_cast<int>(header[0]);
  const char* p = bytes.data() + kHeaderBytes;
  auto read = [&](Eigen::VectorXd& v, const char* what) {
    v.resize(static_cast<Eigen::Index>(n));
    if (n) std::memcpy(v.data(), p, n * sizeof(double));
    p += n * sizeof(double);
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(v[static_cast<Eigen::Index>(i)]))
        throw std::runtime_error(name + ": non-finite " + what + " of node " + std::to_string(i / dim) +
                                 " in the checkpoint");
  };
  read(state.x, "position");
  read(state.v, "velocity");
  read(state.dx_elastic, "elastic displacement");
  if (factors) {
    std::memcpy(counts, p, sizeof counts);
    p += sizeof counts;
    const int limit = std::numeric_limits<int>::max();
    // first and latest iterations are both -1 (no solve ended on the factors yet) or both counts.
    if (counts[0] < 0 || counts[0] > limit || counts[1] < -1 || counts[1] > limit || counts[2] < -1 ||
        counts[2] > limit || (counts[1] < 0) != (counts[2] < 0))
      throw std::runtime_error(name + ": the lagged factors' counts in the checkpoint (" + std::to_string(counts[0]) +
                               " solves, " + std::to_string(counts[1]) + " and " + std::to_string(counts[2]) +
                               " iterations) are out of range");
    state.lagged.solves = static_cast<int>(counts[0]);
    state.lagged.first_iterations = static_cast<int>(counts[1]);
    state.lagged.last_iterations = static_cast<int>(counts[2]);
    read(state.lagged.point, "lagged-factor point");
  }
  return state;
}

CheckpointState read_checkpoint(const std::filesystem::path& path, Index num_nodes, int dim, int max_frame) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open the checkpoint");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ": reading the checkpoint failed");
  return parse_checkpoint(bytes, path.string(), num_nodes, dim, max_frame);
}

}  // namespace dd_opt::elastodynamics::detail
