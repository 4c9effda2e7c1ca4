#pragma once
/// @file
/// Domain decompositions and their subdomain matrices.
///
/// An **overlapping** decomposition comes from an element partition: subdomain i owns its
/// elements and *every node of them*, so nodes on a cut belong to several subdomains (their
/// multiplicity). A **non-overlapping** one comes from a node partition (block Jacobi).
///
/// `SubdomainMatrices` extracts, for every subdomain, the principal submatrix of a global
/// lower-triangular matrix on the subdomain's DOFs. The extraction pattern and the gather map
/// (local value → global value index) are computed once; each refresh is a parallel copy. For
/// DOT's lagged Hessian this is exactly the matrix the original assembles from the subdomain's
/// element blocks plus the missing mass and missing element blocks of its interface nodes,
/// obtained without evaluating any element twice.

#include "dd_opt/decomposition/partitioner.hpp"
#include "dd_opt/parallel/shared_memory_backend.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace dd_opt {

struct Subdomain {
  std::vector<Index> elements;  ///< elements of the partitioned term (empty for node partitions)
  std::vector<Index> nodes;     ///< global node indices, increasing
  std::vector<Index> dofs;      ///< global DOF indices, increasing (nodes × DOFs per node)
  /// Partition of unity on `nodes` (same order): Σ over the subdomains holding a node of its
  /// weight is 1. 1/multiplicity unless the overlap was grown, where it decays linearly towards
  /// the subdomain's outer boundary (`Decomposition::grow_overlap`).
  std::vector<double> weights;
};

struct Decomposition {
  Index num_nodes = 0;
  int dofs_per_node = 1;
  std::vector<Subdomain> subdomains;
  std::vector<Index> multiplicity;  ///< per node: number of subdomains holding it (≥ 1)

  Index num_subdomains() const { return static_cast<Index>(subdomains.size()); }
  /// Nodes held by more than one subdomain.
  Index num_interface_nodes() const {
    return static_cast<Index>(std::count_if(multiplicity.begin(), multiplicity.end(), [](Index m) { return m > 1; }));
  }

  /// From an element partition: element parts in [0, num_parts), nodes duplicated on the cuts.
  /// Nodes touched by no element join subdomain 0.
  static Decomposition overlapping(const ElementIncidence& inc, const std::vector<Index>& element_part,
                                   Index num_parts, int dofs_per_node) {
    if (static_cast<Index>(element_part.size()) != inc.num_elements())
      throw std::invalid_argument("Decomposition: one part per element expected");
    Decomposition d = empty(inc.num_nodes, num_parts, dofs_per_node);
    std::vector<Index> last_seen(inc.num_nodes, -1);
    std::vector<std::vector<Index>> by_part(num_parts);
    for (Index e = 0; e < inc.num_elements(); ++e) {
      const Index p = element_part[e];
      if (p < 0 || p >= num_parts) throw std::invalid_argument("Decomposition: element part out of range");
      by_part[p].push_back(e);
    }
    for (Index p = 0; p < num_parts; ++p) {
      Subdomain& s = d.subdomains[p];
      s.elements = std::move(by_part[p]);
      for (Index e : s.elements)
        for (Index k = inc.offsets[e]; k < inc.offsets[e + 1]; ++k) {
          const Index v = inc.nodes[k];
          if (last_seen[v] != p) {
            last_seen[v] = p;
            s.nodes.push_back(v);
          }
        }
    }
    for (Index v = 0; v < inc.num_nodes; ++v)
      if (last_seen[v] == -1) d.subdomains[0].nodes.push_back(v);
    d.finish();
    return d;
  }

  /// Widens every subdomain by `layers` rings of elements: each layer adds the nodes of every
  /// element that touches one of the subdomain's nodes. `Subdomain::elements` keeps the owned
  /// (non-overlapping) elements; the node and DOF sets grow, and with them the principal
  /// submatrices and the multiplicities. Zero layers is the minimal overlap of an element
  /// partition (the original DOT: only the cut's nodes are shared).
  ///
  /// The partition of unity becomes smooth: a node in ring ℓ of subdomain i (ℓ = 0 for the nodes
  /// it held before the call) gets the raw weight 1 − ℓ/(layers + 1), down to 1/(layers + 1) on
  /// the outermost ring, normalized over the subdomains holding it. Each subdomain solve sees the rest of the mesh as clamped at its outer
  /// boundary; the decaying weight keeps that artificial clamp out of the merged direction,
  /// where a kink would otherwise limit the step (e.g. by the non-inverting step bound).
  /// The subdomains grow concurrently on `backend`.
  template <SubdomainBackend Backend = SharedMemoryBackend>
  void grow_overlap(const ElementIncidence& inc, int layers, const Backend& backend = {}) {
    if (layers < 0) throw std::invalid_argument("Decomposition: overlap layers must be >= 0");
    if (layers == 0) return;
    if (inc.num_nodes != num_nodes) throw std::invalid_argument("Decomposition: incidence does not match the nodes");
    // node -> incident elements (CSR)
    std::vector<Index> first(static_cast<size_t>(num_nodes) + 1, 0), adjacent;
    for (Index v : inc.nodes) ++first[v + 1];
    for (Index v = 0; v < num_nodes; ++v) first[v + 1] += first[v];
    adjacent.resize(inc.nodes.size());
    {
      std::vector<Index> fill(first.begin(), first.end() - 1);
      for (Index e = 0; e < inc.num_elements(); ++e)
        for (Index k = inc.offsets[e]; k < inc.offsets[e + 1]; ++k) adjacent[fill[inc.nodes[k]]++] = e;
    }
    std::vector<std::vector<Index>> ring(subdomains.size());  // per subdomain, per node (in order)
    backend.for_each_subdomain(num_subdomains(), [&](Index s) {
      std::vector<Index>& nodes = subdomains[s].nodes;
      std::vector<Index>& rings = ring[s];
      std::vector<char> in(num_nodes, 0), element_seen(inc.num_elements(), 0);
      for (Index v : nodes) in[v] = 1;
      rings.assign(nodes.size(), 0);
      std::vector<Index> frontier = nodes;
      for (int layer = 0; layer < layers && !frontier.empty(); ++layer) {
        std::vector<Index> added;
        for (Index v : frontier)
          for (Index k = first[v]; k < first[v + 1]; ++k) {
            const Index e = adjacent[k];
            if (element_seen[e]) continue;
            element_seen[e] = 1;
            for (Index j = inc.offsets[e]; j < inc.offsets[e + 1]; ++j) {
              const Index u = inc.nodes[j];
              if (!in[u]) {
                in[u] = 1;
                added.push_back(u);
              }
            }
          }
        nodes.insert(nodes.end(), added.begin(), added.end());
        rings.insert(rings.end(), added.size(), layer + 1);
        frontier = std::move(added);
      }
      // sort nodes, carrying their rings along
      std::vector<Index> order(nodes.size());
      for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<Index>(k);
      std::sort(order.begin(), order.end(), [&](Index x, Index y) { return nodes[x] < nodes[y]; });
      std::vector<Index> sorted_nodes(nodes.size()), sorted_rings(nodes.size());
      for (size_t k = 0; k < order.size(); ++k) {
        sorted_nodes[k] = nodes[order[k]];
        sorted_rings[k] = rings[order[k]];
      }
      nodes = std::move(sorted_nodes);
      rings = std::move(sorted_rings);
    });
    finish();
    std::vector<double> total(num_nodes, 0.0);
    for (Index s = 0; s < num_subdomains(); ++s) {
      Subdomain& sd = subdomains[s];
      for (size_t k = 0; k < sd.nodes.size(); ++k) {
        sd.weights[k] = 1.0 - static_cast<double>(ring[s][k]) / (layers + 1);
        total[sd.nodes[k]] += sd.weights[k];
      }
    }
    for (Subdomain& sd : subdomains)
      for (size_t k = 0; k < sd.nodes.size(); ++k) sd.weights[k] /= total[sd.nodes[k]];
  }

  /// From a node partition: node parts in [0, num_parts), no overlap.
  static Decomposition non_overlapping(Index num_nodes, const std::vector<Index>& node_part, Index num_parts,
                                       int dofs_per_node) {
    if (static_cast<Index>(node_part.size()) != num_nodes)
      throw std::invalid_argument("Decomposition: one part per node expected");
    Decomposition d = empty(num_nodes, num_parts, dofs_per_node);
    for (Index v = 0; v < num_nodes; ++v) {
      if (node_part[v] < 0 || node_part[v] >= num_parts) throw std::invalid_argument("Decomposition: node part out of range");
      d.subdomains[node_part[v]].nodes.push_back(v);
    }
    d.finish();
    return d;
  }

 private:
  static Decomposition empty(Index num_nodes, Index num_parts, int dofs_per_node) {
    if (num_parts < 1) throw std::invalid_argument("Decomposition: need at least one part");
    Decomposition d;
    d.num_nodes = num_nodes;
    d.dofs_per_node = dofs_per_node;
    d.subdomains.resize(num_parts);
    return d;
  }
  void finish() {
    multiplicity.assign(num_nodes, 0);
    for (Subdomain& s : subdomains) {
      std::sort(s.nodes.begin(), s.nodes.end());
      s.dofs.resize(s.nodes.size() * dofs_per_node);
      for (size_t k = 0; k < s.nodes.size(); ++k) {
        ++multiplicity[s.nodes[k]];
        for (int c = 0; c < dofs_per_node; ++c) s.dofs[k * dofs_per_node + c] = s.nodes[k] * dofs_per_node + c;
      }
    }
    for (Subdomain& s : subdomains) {
      s.weights.resize(s.nodes.size());
      for (size_t k = 0; k < s.nodes.size(); ++k) s.weights[k] = 1.0 / static_cast<double>(multiplicity[s.nodes[k]]);
    }
  }
};

/// Principal submatrices of a global lower-triangular matrix on each subdomain's DOFs.
class SubdomainMatrices {
 public:
  SubdomainMatrices() = default;
  /// Precomputes each subdomain's pattern and gather map from the global `pattern`, the
  /// subdomains concurrently on `backend`.
  template <SubdomainBackend Backend = SharedMemoryBackend>
  SubdomainMatrices(const SparseMatrix& pattern, const Decomposition& decomposition, const Backend& backend = {}) {
    const Index n = static_cast<Index>(pattern.rows());
    const Index ns = decomposition.num_subdomains();
    matrices_.resize(ns);
    gather_.resize(ns);
    backend.for_each_subdomain(ns, [&](Index s) {
      const std::vector<Index>& dofs = decomposition.subdomains[s].dofs;
      std::vector<Index> local(n, -1);  // global DOF -> local DOF
      for (size_t k = 0; k < dofs.size(); ++k) local[dofs[k]] = static_cast<Index>(k);
      const Index nl = static_cast<Index>(dofs.size());
      std::vector<Index> outer(static_cast<size_t>(nl) + 1, 0), inner;
      std::vector<Index>& gather = gather_[s];
      for (Index c = 0; c < nl; ++c) {
        const Index gc = dofs[c];
        for (SparseMatrix::InnerIterator it(pattern, gc); it; ++it) {
          const Index lr = local[it.row()];
          if (lr >= 0) {
            inner.push_back(lr);
            gather.push_back(static_cast<Index>(&it.value() - pattern.valuePtr()));
          }
        }
        outer[c + 1] = static_cast<Index>(inner.size());
      }
      SparseMatrix& A = matrices_[s];
      A.resize(nl, nl);
      A.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
      std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
      std::copy(inner.begin(), inner.end(), A.innerIndexPtr());
      std::fill(A.valuePtr(), A.valuePtr() + inner.size(), 0.0);
    });
  }

  /// Copies the values of `global` (which has the pattern given at construction) into every
  /// subdomain matrix.
  void gather(const SparseMatrix& global, Index s) {
    const double* values = global.valuePtr();
    double* local = matrices_[s].valuePtr();
    const std::vector<Index>& map = gather_[s];
    for (size_t k = 0; k < map.size(); ++k) local[k] = values[map[k]];
  }
  template <SubdomainBackend Backend = SharedMemoryBackend>
  void gather_all(const SparseMatrix& global, const Backend& backend = {}) {
    backend.for_each_subdomain(num_subdomains(), [&](Index s) { gather(global, s); });
  }

  Index num_subdomains() const { return static_cast<Index>(matrices_.size()); }
  const SparseMatrix& matrix(Index s) const { return matrices_[s]; }

 private:
  std::vector<SparseMatrix> matrices_;
  std::vector<std::vector<Index>> gather_;
};

/// The two shapes of decomposition the methods use.
enum class DecompositionLayout {
  /// From an element partition: a subdomain is the nodes of its elements, so neighbouring
  /// subdomains share their interface nodes (DOT, GSDD, ADMM-DD); widened by `overlap_layers`.
  kOverlapping,
  /// From a node partition: every node in exactly one subdomain (block Jacobi).
  kNonOverlapping,
};

/// Partitions the mesh `inc` with `partitioner` and builds the decomposition, the one place
/// every method's subdomains come from. The part count is `count.resolve(num_nodes)`, at most
/// one part per element (overlapping) or per node (non-overlapping). An overlapping
/// decomposition is then widened by `overlap_layers` rings of elements
/// (`Decomposition::grow_overlap`); a non-overlapping one refuses `overlap_layers` > 0.
template <Partitioner Part, SubdomainBackend Backend = SharedMemoryBackend>
Decomposition partition_into_subdomains(const ElementIncidence& inc, DecompositionLayout layout, PartCount count,
                                        int dofs_per_node, int overlap_layers, const Part& partitioner,
                                        const Backend& backend = {}) {
  if (layout == DecompositionLayout::kNonOverlapping) {
    if (overlap_layers != 0)
      throw std::invalid_argument("a non-overlapping decomposition takes no overlap layers (got " +
                                  std::to_string(overlap_layers) + ")");
    const Index parts = std::min<Index>(count.resolve(inc.num_nodes), std::max<Index>(1, inc.num_nodes));
    return Decomposition::non_overlapping(inc.num_nodes, partitioner.partition_nodes(inc, parts), parts,
                                          dofs_per_node);
  }
  const Index parts = std::min<Index>(count.resolve(inc.num_nodes), std::max<Index>(1, inc.num_elements()));
  Decomposition d = Decomposition::overlapping(inc, partitioner.partition_elements(inc, parts), parts, dofs_per_node);
  d.grow_overlap(inc, overlap_layers, backend);
  return d;
}

}  // namespace dd_opt
