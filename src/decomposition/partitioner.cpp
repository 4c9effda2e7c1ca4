// The compiled part of the partitioners (include/dd_opt/decomposition/partitioner.hpp): the
// part-count rule, the label partitioner and the METIS calls. Only this file sees METIS.
#include "dd_opt/decomposition/partitioner.hpp"

#include "../linear/metis_lock.hpp"

#include <metis.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace dd_opt {

Index PartCount::resolve(Index num_nodes) const {
  if (parts > 0) return parts;
  if (nodes_per_part > 0) {
    if (num_nodes < 0) throw std::invalid_argument("PartCount: the node count must be >= 0");
    return num_nodes / nodes_per_part + 1;
  }
  throw std::invalid_argument("PartCount: set parts or nodes_per_part to a positive value");
}

namespace {

bool all_parts_used(const std::vector<Index>& part, Index num_parts) {
  std::vector<char> used(num_parts, 0);
  for (Index p : part) used[p] = 1;
  return std::all_of(used.begin(), used.end(), [](char u) { return u != 0; });
}

// METIS_PartMeshDual (dual = true: one part per element) or METIS_PartMeshNodal (one per node),
// first asking for contiguous parts, then without that constraint.
std::vector<Index> metis_partition(const ElementIncidence& inc, Index num_parts, bool dual, Index common_nodes) {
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
  idx_t ncommon = common_nodes > 0 ? common_nodes : std::max<Index>(1, inc.nodes_per_element() - 1);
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
    const std::lock_guard lock(detail::metis_mutex());  // ../linear/metis_lock.hpp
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

}  // namespace

std::vector<Index> MetisPartitioner::partition_elements(const ElementIncidence& inc, Index num_parts) const {
  return metis_partition(inc, num_parts, /*dual=*/true, common_nodes_);
}

std::vector<Index> MetisPartitioner::partition_nodes(const ElementIncidence& inc, Index num_parts) const {
  return metis_partition(inc, num_parts, /*dual=*/false, common_nodes_);
}

std::vector<Index> LabelPartitioner::partition_elements(const ElementIncidence& inc, Index num_parts) const {
  if (static_cast<Index>(labels_.size()) != inc.num_elements())
    throw std::invalid_argument("LabelPartitioner: " + std::to_string(labels_.size()) + " labels for " +
                                std::to_string(inc.num_elements()) + " elements");
  for (Index l : labels_)
    if (l < 0 || l >= num_parts)
      throw std::invalid_argument("LabelPartitioner: label " + std::to_string(l) + " outside [0, " +
                                  std::to_string(num_parts) + ")");
  return labels_;
}

std::vector<Index> LabelPartitioner::partition_nodes(const ElementIncidence& inc, Index num_parts) const {
  const std::vector<Index> elements = partition_elements(inc, num_parts);
  std::vector<Index> node_part(inc.num_nodes, num_parts);
  for (Index e = 0; e < inc.num_elements(); ++e)
    for (Index k = inc.offsets[e]; k < inc.offsets[e + 1]; ++k)
      node_part[inc.nodes[k]] = std::min(node_part[inc.nodes[k]], elements[e]);
  for (Index& p : node_part)
    if (p == num_parts) p = 0;  // nodes touched by no element
  return node_part;
}

}  // namespace dd_opt
