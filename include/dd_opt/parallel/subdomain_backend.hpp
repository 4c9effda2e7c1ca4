#pragma once
/// @file
/// The seam between the domain-decomposed methods and where their subdomains live: the concept
/// `SubdomainBackend`.
///
/// DOT's initial inverse (initial_inverse/decomposed_inverse.hpp), the L-BFGS two-loop built
/// on it, GSDD and ADMM-DD do every per-subdomain loop, the merge of the subdomain solutions and
/// every global reduction through a backend, never through TBB, MPI or threads directly. A
/// shared-memory backend (`SharedMemoryBackend`, every subdomain in this process) and a
/// distributed one (some subdomains per MPI rank, each rank holding the entries of the vectors
/// it needs) differ only here:
///
///     void for_each_subdomain(Index count, F f) const;
///         f(s) for every subdomain s in [0, count) this rank owns, concurrently; f must not
///         touch another subdomain's state
///     void for_each_range(Index count, F f) const;
///         f(begin, end) over disjoint ranges covering [0, count) — this rank's entries of a
///         vector of that length — concurrently
///     bool owns(Index subdomain) const;
///     void merge_sum(Vector& v) const;
///         v holds, per entry, the sum over this rank's subdomains; afterwards the sum over all
///         (the overlap exchange; nothing to do in one process)
///     double sum(double local) const;   double min(double local) const;
///         the global reductions of per-rank partial values
///     double dot(const Vector& a, const Vector& b) const;   aᵀb over all ranks
///     int num_ranks() const;
///
/// The results of a method must not depend on how `for_each_subdomain` and `for_each_range`
/// schedule their calls: each call writes only its own subdomain's state or its own range.

#include "dd_opt/core/types.hpp"

#include <concepts>

namespace dd_opt {

namespace detail {
// Callables the concept checks the loops with: any invocable of these shapes must be accepted.
using SubdomainTask = void (*)(Index);
using RangeTask = void (*)(Index, Index);
}  // namespace detail

template <class B>
concept SubdomainBackend =
    requires(const B& backend, Index i, Vector& v, const Vector& a, double x, detail::SubdomainTask subdomain_task,
             detail::RangeTask range_task) {
      backend.for_each_subdomain(i, subdomain_task);
      backend.for_each_range(i, range_task);
      { backend.owns(i) } -> std::convertible_to<bool>;
      backend.merge_sum(v);
      { backend.sum(x) } -> std::convertible_to<double>;
      { backend.min(x) } -> std::convertible_to<double>;
      { backend.dot(a, a) } -> std::convertible_to<double>;
      { backend.num_ranks() } -> std::convertible_to<int>;
    };

}  // namespace dd_opt
