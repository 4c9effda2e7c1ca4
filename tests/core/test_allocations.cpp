// Heap allocations inside the iteration loop of DOT and L-BFGS-H, counted by replacing the C
// allocator of this executable on every thread: operator new, Eigen and CHOLMOD allocate through
// it (TBB too, unless its own scalable allocator is installed, which bypasses malloc). After a
// solve's first iteration (which sizes the loop's vectors) an iteration allocates nothing: its
// vectors, the L-BFGS history, the back-solves' workspace and the merge are reused.
#include <doctest/doctest.h>

#include "dd_opt/initial_inverse/decomposed_inverse.hpp"
#include "dd_opt/solvers/lbfgs.hpp"
#include "spring_net.hpp"

#include <atomic>
#include <cstddef>
#include <cstring>
#include <vector>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

namespace {
std::atomic<long long> allocations{0};

void count() { allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  void* p = __libc_memalign(alignment, size);
  if (!p) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}

using namespace dd_opt;
using test_support::make_problem;
using test_support::SpringNet;

namespace {

/// The allocation count after each iteration of a solve of `op` on a 30 x 20 spring net (index
/// k: after iteration k), at most `max_iterations` of them.
template <class Op, class P>
std::vector<long long> allocations_per_iteration(const P& obj, const SpringNet& net, Op& op, int max_iterations) {
  std::vector<long long> after(static_cast<std::size_t>(max_iterations) + 1, -1);
  LbfgsOptions options = dot_default_options();
  options.stopping.gradient_tolerance = 1e-12;
  options.stopping.max_iterations = max_iterations;
  options.keep_records = false;  // a kept record is a push_back per iteration, by request
  options.callback = [&](const IterationRecord& r, const Vector&) {
    after[static_cast<std::size_t>(r.iteration)] = allocations.load();
    return CallbackResult::kContinue;
  };
  Vector x = net.rest_positions;
  const SolverSummary s = solve_lbfgs(obj, x, op, options);
  INFO(s.brief_report());
  REQUIRE(s.iterations == max_iterations);
  return after;
}

}  // namespace

TEST_CASE("this executable's allocator counts operator new, malloc and posix_memalign") {
  long long before = allocations.load();
  auto* block = new std::vector<double>(100);  // the vector and its storage
  asm volatile("" : : "r"(block) : "memory");  // kept: the calls may not be elided
  CHECK(allocations.load() - before == 2);
  delete block;
  before = allocations.load();
  void* p = std::malloc(8);
  asm volatile("" : : "r"(p) : "memory");
  std::free(p);
  CHECK(allocations.load() - before == 1);
  before = allocations.load();
  void* aligned = nullptr;
  REQUIRE(posix_memalign(&aligned, 64, 128) == 0);
  asm volatile("" : : "r"(aligned) : "memory");
  std::free(aligned);
  CHECK(allocations.load() - before == 1);
}

TEST_CASE("after its first iteration a DOT or L-BFGS-H iteration allocates nothing") {
  SpringNet net(30, 20);
  const auto obj = make_problem(net);
  // More than the history of 5 pairs: the ring of pairs wraps. (L-BFGS-H reaches |g| ~ 1e-12 in
  // 12 iterations here, DOT on 4 subdomains in more than 25.)
  constexpr int kDotIterations = 25, kLaggedIterations = 10;
  auto dot = make_dot_operator(obj, net.springs, MetisPartitioner(), PartCount{4});
  LaggedHessianInverse<std::decay_t<decltype(obj)>> lagged;
  for (int round = 0; round < 2; ++round) {  // a second solve on kept operators too
    CAPTURE(round);
    const std::vector<long long> on_dot = allocations_per_iteration(obj, net, dot, kDotIterations);
    const std::vector<long long> on_lagged = allocations_per_iteration(obj, net, lagged, kLaggedIterations);
    for (int k = 2; k <= kDotIterations; ++k) {
      CAPTURE(k);
      CHECK(on_dot[k] - on_dot[k - 1] == 0);
      if (k <= kLaggedIterations) CHECK(on_lagged[k] - on_lagged[k - 1] == 0);
    }
  }
}
