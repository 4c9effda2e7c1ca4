#include "checkpoint.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace dd_opt::elastodynamics::detail {

CheckpointState parse_checkpoint(std::string_view bytes, const std::string& name, Index num_nodes, int dim,
                                 int max_frame) {
  std::int64_t header[3];
  constexpr std::size_t kHeaderBytes = sizeof kCheckpointMagic + sizeof header;
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0)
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
  const std::size_t expected = kHeaderBytes + 3 * n * sizeof(double);
  if (bytes.size() < expected) throw std::runtime_error(name + ": truncated checkpoint");
  if (bytes.size() > expected)
    throw std::runtime_error(name + ": " + std::to_string(bytes.size() - expected) +
                             " unexpected bytes after the checkpoint's data");
  CheckpointState state;
  state.frame = static_cast<int>(header[0]);
  const char* p = bytes.data() + kHeaderBytes;
  const char* what[3] = {"position", "velocity", "elastic displacement"};
  int k = 0;
  for (Eigen::VectorXd* v : {&state.x, &state.v, &state.dx_elastic}) {
    v->resize(static_cast<Eigen::Index>(n));
    if (n) std::memcpy(v->data(), p, n * sizeof(double));
    p += n * sizeof(double);
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite((*v)[static_cast<Eigen::Index>(i)]))
        throw std::runtime_error(name + ": non-finite " + what[k] + " of node " + std::to_string(i / dim) +
                                 " in the checkpoint");
    ++k;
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
