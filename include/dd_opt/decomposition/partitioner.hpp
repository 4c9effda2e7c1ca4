#pragma once
/// @file
/// Partitioners: split the elements (or the nodes) of an element energy into parts.
///
/// A partitioner sees only connectivity — an `ElementIncidence` (which nodes each element
/// touches) — and returns a part id per element (`partition_elements`) or per node
/// (`partition_nodes`). Any type with these members models the `Partitioner` concept:
///
///     std::vector<Index> partition_elements(const ElementIncidence&, Index num_parts) const;
///     std::vector<Index> partition_nodes(const ElementIncidence&, Index num_parts) const;
///     std::string name() const;
///
/// All partitioners here are deterministic: the same input gives the same parts.
///
/// Part of `dd_opt::decomposition` (compiled): the METIS calls are in
/// src/decomposition/partitioner.cpp, which links METIS privately; this header does not
/// include <metis.h>.

#include "dd_opt/core/types.hpp"
#include "dd_opt/energy/element_energy.hpp"

#include <algorithm>
#include <concepts>
#include <stdexcept>
#include <string>
#include <vector>

namespace dd_opt {

/// Element → node incidence in CSR form: element e touches `nodes[offsets[e] .. offsets[e+1])`.
struct ElementIncidence {
  Index num_nodes = 0;
  std::vector<Index> offsets{0};
  std::vector<Index> nodes;
  Index num_elements() const { return static_cast<Index>(offsets.size()) - 1; }
  Index nodes_per_element() const { return num_elements() > 0 ? offsets[1] - offsets[0] : 0; }
};

/// The incidence of an element energy's stencils.
template <ElementEnergy E>
ElementIncidence incidence_of(const E& energy, Index num_nodes) {
  ElementIncidence inc;
  inc.num_nodes = num_nodes;
  const Index m = energy.num_elements();
  inc.offsets.resize(static_cast<size_t>(m) + 1);
  inc.nodes.reserve(static_cast<size_t>(m) * E::kNodes);
  for (Index e = 0; e < m; ++e) {
    for (Index v : energy.element_nodes(e)) inc.nodes.push_back(v);
    inc.offsets[e + 1] = static_cast<Index>(inc.nodes.size());
  }
  return inc;
}

/// How many parts: a fixed count, or one part per `nodes_per_part` nodes. This is THE
/// subdomain-count rule of the library and of every problem (scene files' `subdomains` /
/// `nodes_per_subdomain`, the original DOT scripts' `timeStepper DOT -1 B`).
///
/// Rule: `parts` if it is > 0; else, with B = `nodes_per_part` > 0, ⌊n / B⌋ + 1 parts for n
/// nodes — the original DOT code's integer division plus one, not a ceiling: it differs from
/// ⌈n / B⌉ when B divides n (192 nodes, B = 64 → 4 parts; horse7K 7476 / 1024 → 8; n < B → 1).
/// Neither set (or negative): std::invalid_argument, as is a negative node count.
struct PartCount {
  Index parts = 0;           ///< > 0: use exactly this many
  Index nodes_per_part = 0;  ///< > 0 (and parts == 0): ⌊num_nodes / nodes_per_part⌋ + 1 parts

  Index resolve(Index num_nodes) const;
};

template <class T>
concept Partitioner = requires(const T& p, const ElementIncidence& inc, Index parts) {
  { p.partition_elements(inc, parts) } -> std::convertible_to<std::vector<Index>>;
  { p.partition_nodes(inc, parts) } -> std::convertible_to<std::vector<Index>>;
  { p.name() } -> std::convertible_to<std::string>;
};

/// METIS k-way partitions with the option set of the original DOT code (edge-cut objective,
/// SHEM coarsening, recursive-bisection initial partition, greedy refinement, minimal
/// connectivity, contiguous parts where the mesh is connected, 3 cuts, 10 refinement
/// iterations, 3% imbalance, METIS's default seed).
class MetisPartitioner {
 public:
  /// @param common_nodes nodes two elements must share to be adjacent in the dual graph;
  ///        0 = one less than the stencil size (faces of tets, edges of triangles).
  explicit MetisPartitioner(Index common_nodes = 0) : common_nodes_(common_nodes) {}

  std::string name() const { return "metis"; }

  /// Dual-graph (element) partition: METIS_PartMeshDual.
  std::vector<Index> partition_elements(const ElementIncidence& inc, Index num_parts) const;
  /// Nodal partition: METIS_PartMeshNodal (for non-overlapping block Jacobi).
  std::vector<Index> partition_nodes(const ElementIncidence& inc, Index num_parts) const;

 private:
  Index common_nodes_;
};

/// Parts given by the user: one label per element (labels in [0, num_parts)). The node
/// partition assigns each node the smallest label among its elements.
class LabelPartitioner {
 public:
  explicit LabelPartitioner(std::vector<Index> element_labels) : labels_(std::move(element_labels)) {}
  std::string name() const { return "labels"; }

  std::vector<Index> partition_elements(const ElementIncidence& inc, Index num_parts) const;
  std::vector<Index> partition_nodes(const ElementIncidence& inc, Index num_parts) const;

 private:
  std::vector<Index> labels_;
};

}  // namespace dd_opt
