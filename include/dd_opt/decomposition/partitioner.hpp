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

#include "dd_opt/core/types.hpp"
#include "dd_opt/energy/element_energy.hpp"

#include <metis.h>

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

  Index resolve(Index num_nodes) const {
    if (parts > 0) return parts;
    if (nodes_per_part > 0) {
      if (num_nodes < 0) throw std::invalid_argument("PartCount: the node count must be >= 0");
      return num_nodes / nodes_per_part + 1;
    }
    throw std::invalid_argument("PartCount: set parts or nodes_per_part to a positive value");
  }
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
  std::vector<Index> partition_elements(const ElementIncidence& inc, Index num_parts) const {
    return run(inc, num_parts, /*dual=*/true);
  }
  /// Nodal partition: METIS_PartMeshNodal (for non-overlapping block Jacobi).
  std::vector<Index> partition_nodes(const ElementIncidence& inc, Index num_parts) const {
    return run(inc, num_parts, /*dual=*/false);
  }

 private:
  std::vector<Index> run(const ElementIncidence& inc, Index num_parts, bool dual) const {
    const Index m = inc.num_elements();
    if (num_parts < 1) throw std::invalid_argument("MetisPartitioner: num_parts must be >= 1");
    const Index count = dual ? m : inc.num_nodes;
    if (num_parts == 1 || count == 0) return std::vector<Index>(count, 0);
    if (num_parts > count)
      throw std::invalid_argument("MetisPartitioner: " + std::to_string(num_parts) + " parts for " +
                                  std::to_string(count) + (dual ? " elements" : " nodes"));
    std::vector<idx_t> eptr(inc.offsets.begin(), inc.offsets.end());
    std::vector<idx_t> eind(inc.nodes.begin(), inc.nodes.end());
    idx_t ne = m, nn = inc.num_nodes, nparts = num_parts, objval = 0;
    idx_t ncommon = common_nodes_ > 0 ? common_nodes_ : std::max<Index>(1, inc.nodes_per_element() - 1);
    std::vector<idx_t> epart(static_cast<size_t>(std::max<Index>(m, 1))), npart(static_cast<size_t>(std::max<Index>(nn, 1)));
    for (int contig : {1, 0}) {
      idx_t options[METIS_NOPTIONS];
      METIS_SetDefaultOptions(options);
      options[METIS_OPTION_PTYPE] = METIS_PTYPE_KWAY;
      options[METIS_OPTION_OBJTYPE] = METIS_OBJTYPE_CUT;
      options[METIS_OPTION_CTYPE] = METIS_CTYPE_SHEM;
      options[METIS_OPTION_IPTYPE] = METIS_IPTYPE_METISRB;
      options[METIS_OPTION_RTYPE] = METIS_RTYPE_GREEDY;
      options[METIS_OPTION_MINCONN] = 1;
      options[METIS_OPTION_CONTIG] = contig;
      options[METIS_OPTION_NCUTS] = 3;
      options[METIS_OPTION_NITER] = 10;
      options[METIS_OPTION_UFACTOR] = 30;
      options[METIS_OPTION_NUMBERING] = 0;
      options[METIS_OPTION_DBGLVL] = 0;
      const int status = dual ? METIS_PartMeshDual(&ne, &nn, eptr.data(), eind.data(), nullptr, nullptr, &ncommon,
                                                   &nparts, nullptr, options, &objval, epart.data(), npart.data())
                              : METIS_PartMeshNodal(&ne, &nn, eptr.data(), eind.data(), nullptr, nullptr, &nparts,
                                                    nullptr, options, &objval, epart.data(), npart.data());
      if (status == METIS_OK) {
        const std::vector<idx_t>& part = dual ? epart : npart;
        std::vector<Index> result(part.begin(), part.begin() + count);
        if (all_parts_used(result, num_parts)) return result;
      }
    }
    throw std::runtime_error("MetisPartitioner: METIS could not split the mesh into " + std::to_string(num_parts) +
                             " non-empty parts");
  }

  static bool all_parts_used(const std::vector<Index>& part, Index num_parts) {
    std::vector<char> used(num_parts, 0);
    for (Index p : part) used[p] = 1;
    return std::all_of(used.begin(), used.end(), [](char u) { return u != 0; });
  }

  Index common_nodes_;
};

/// Parts given by the user: one label per element (labels in [0, num_parts)). The node
/// partition assigns each node the smallest label among its elements.
class LabelPartitioner {
 public:
  explicit LabelPartitioner(std::vector<Index> element_labels) : labels_(std::move(element_labels)) {}
  std::string name() const { return "labels"; }

  std::vector<Index> partition_elements(const ElementIncidence& inc, Index num_parts) const {
    if (static_cast<Index>(labels_.size()) != inc.num_elements())
      throw std::invalid_argument("LabelPartitioner: " + std::to_string(labels_.size()) + " labels for " +
                                  std::to_string(inc.num_elements()) + " elements");
    for (Index l : labels_)
      if (l < 0 || l >= num_parts)
        throw std::invalid_argument("LabelPartitioner: label " + std::to_string(l) + " outside [0, " +
                                    std::to_string(num_parts) + ")");
    return labels_;
  }
  std::vector<Index> partition_nodes(const ElementIncidence& inc, Index num_parts) const {
    const std::vector<Index> elements = partition_elements(inc, num_parts);
    std::vector<Index> node_part(inc.num_nodes, num_parts);
    for (Index e = 0; e < inc.num_elements(); ++e)
      for (Index k = inc.offsets[e]; k < inc.offsets[e + 1]; ++k)
        node_part[inc.nodes[k]] = std::min(node_part[inc.nodes[k]], elements[e]);
    for (Index& p : node_part)
      if (p == num_parts) p = 0;  // nodes touched by no element
    return node_part;
  }

 private:
  std::vector<Index> labels_;
};

}  // namespace dd_opt
