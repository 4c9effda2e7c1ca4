#pragma once
/// @file
/// The seam between DOT and where its subdomains live.
///
/// DOT's per-subdomain work (factorizations, back-solves, restriction and merge) and the
/// reductions around it go through a *backend*. `SharedMemoryBackend` runs every subdomain in
/// this process with TBB. A distributed backend (one or more subdomains per MPI rank) provides
/// the same members: `for_each_subdomain` visits the subdomains this rank owns, `owns` says which
/// those are, `merge_sum` completes a partially summed vector across ranks (the overlap
/// exchange), and `sum`/`min` are the global reductions (energy sums, dot products, the step
/// bound). The solvers never call MPI, TBB or threads directly for subdomain work.

#include "dd_opt/core/types.hpp"

#include <tbb/parallel_for.h>

namespace dd_opt {

class SharedMemoryBackend {
 public:
  /// Calls f(s) for every subdomain s in [0, count) owned here, concurrently.
  template <class F>
  void for_each_subdomain(Index count, F&& f) const {
    tbb::parallel_for(Index(0), count, [&](Index s) { f(s); }, tbb::simple_partitioner());
  }
  bool owns(Index /*subdomain*/) const { return true; }
  /// Completes a vector each rank summed over its own subdomains (nothing to do in one process).
  void merge_sum(Vector& /*v*/) const {}
  double sum(double local) const { return local; }
  double min(double local) const { return local; }
  double dot(const Vector& a, const Vector& b) const { return a.dot(b); }
  int num_ranks() const { return 1; }
};

}  // namespace dd_opt
