#pragma once
/// @file
/// `SharedMemoryBackend`: every subdomain in this process, the loops on TBB's threads. The
/// `SubdomainBackend` the methods use unless given another (parallel/subdomain_backend.hpp).

#include "dd_opt/core/types.hpp"
#include "dd_opt/parallel/subdomain_backend.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace dd_opt {

class SharedMemoryBackend {
 public:
  /// Calls f(s) for every subdomain s in [0, count), one TBB task per subdomain (subdomains are
  /// few and each is a large piece of work: a factorization or a back-solve).
  template <class F>
  void for_each_subdomain(Index count, F&& f) const {
    tbb::parallel_for(Index(0), count, [&](Index s) { f(s); }, tbb::simple_partitioner());
  }
  /// Calls f(begin, end) on ranges of at least `kRangeGrain` entries covering [0, count).
  template <class F>
  void for_each_range(Index count, F&& f) const {
    tbb::parallel_for(tbb::blocked_range<Index>(0, count, kRangeGrain),
                      [&](const tbb::blocked_range<Index>& r) { f(r.begin(), r.end()); });
  }
  bool owns(Index /*subdomain*/) const { return true; }
  /// Nothing to complete: this process summed over every subdomain.
  void merge_sum(Vector& /*v*/) const {}
  double sum(double local) const { return local; }
  double min(double local) const { return local; }
  double dot(const Vector& a, const Vector& b) const { return a.dot(b); }
  int num_ranks() const { return 1; }

  /// Entries per task of `for_each_range`: a few microseconds of merge work.
  static constexpr Index kRangeGrain = 4096;
};

static_assert(SubdomainBackend<SharedMemoryBackend>);

}  // namespace dd_opt
