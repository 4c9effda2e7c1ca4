#pragma once
/// @file
/// Greedy element colouring: elements of one colour share no node, so their contributions can
/// be scattered concurrently without locks, and the order in which contributions reach any one
/// matrix or vector entry is fixed by the colour order — independent of the thread count.

#include "dd_opt/core/types.hpp"

#include <algorithm>
#include <array>
#include <vector>

namespace dd_opt {

/// Elements grouped by colour: colour c holds `elements[offsets[c] .. offsets[c+1])`, in
/// increasing element index.
struct ElementColoring {
  std::vector<Index> offsets{0};
  std::vector<Index> elements;
  Index num_colors() const { return static_cast<Index>(offsets.size()) - 1; }
};

/// Colours `num_elements` elements whose stencils are given by `nodes_of(e)` (an array-like of
/// node indices in `[0, num_nodes)`). Deterministic: elements are visited in index order and take
/// the smallest colour not used by an element sharing a node.
template <class NodesOf>
ElementColoring color_elements(Index num_nodes, Index num_elements, NodesOf&& nodes_of) {
  // node -> incident elements (CSR)
  std::vector<Index> start(static_cast<size_t>(num_nodes) + 1, 0);
  for (Index e = 0; e < num_elements; ++e)
    for (Index v : nodes_of(e)) ++start[v + 1];
  for (Index v = 0; v < num_nodes; ++v) start[v + 1] += start[v];
  std::vector<Index> incident(start.back());
  {
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (Index e = 0; e < num_elements; ++e)
      for (Index v : nodes_of(e)) incident[fill[v]++] = e;
  }
  std::vector<Index> color(num_elements, -1);
  std::vector<Index> seen_by;  // seen_by[c] == e  <=>  colour c is taken by a neighbour of e
  Index num_colors = 0;
  for (Index e = 0; e < num_elements; ++e) {
    for (Index v : nodes_of(e))
      for (Index k = start[v]; k < start[v + 1]; ++k) {
        const Index c = color[incident[k]];
        if (c >= 0) seen_by[c] = e;
      }
    Index c = 0;
    while (c < num_colors && seen_by[c] == e) ++c;
    if (c == num_colors) {
      ++num_colors;
      seen_by.push_back(-1);
    }
    color[e] = c;
  }
  ElementColoring result;
  result.offsets.assign(static_cast<size_t>(num_colors) + 1, 0);
  for (Index e = 0; e < num_elements; ++e) ++result.offsets[color[e] + 1];
  for (Index c = 0; c < num_colors; ++c) result.offsets[c + 1] += result.offsets[c];
  result.elements.resize(num_elements);
  std::vector<Index> fill(result.offsets.begin(), result.offsets.end() - 1);
  for (Index e = 0; e < num_elements; ++e) result.elements[fill[color[e]]++] = e;
  return result;
}

}  // namespace dd_opt
