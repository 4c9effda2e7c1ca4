// SparseCholesky (linear/sparse_cholesky.hpp): factorizations analyzed on several threads at
// once, as DOT's subdomains are, give the same bits as one analyzed alone; CHOLMOD's solves
// after the first allocate nothing.
#include "dd_opt/linear/sparse_cholesky.hpp"

#include <SuiteSparse_config.h>
#include <doctest/doctest.h>

#include <cstdlib>
#include <thread>
#include <vector>

using namespace dd_opt;

namespace {

/// The lower triangle of an m × m × m grid's 27-point stencil with 3 coupled DOFs per node (as an
/// elasticity Hessian on tets), diagonally dominant: large enough that CHOLMOD's ordering tries
/// METIS beside AMD (without the METIS lock this test failed 5 runs out of 5).
SparseMatrix grid_stencil_lower(int m) {
  auto node = [m](int i, int j, int k) { return static_cast<Index>((k * m + j) * m + i); };
  std::vector<Eigen::Triplet<double, Index>> t;
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i)
        for (int dk = -1; dk <= 1; ++dk)
          for (int dj = -1; dj <= 1; ++dj)
            for (int di = -1; di <= 1; ++di) {
              const int a = i + di, b = j + dj, c = k + dk;
              if (a < 0 || b < 0 || c < 0 || a >= m || b >= m || c >= m) continue;
              const Index u = node(i, j, k), v = node(a, b, c);
              if (v > u) continue;
              for (int p = 0; p < 3; ++p)
                for (int q = 0; q < 3; ++q) {
                  const Index row = 3 * u + p, col = 3 * v + q;
                  if (col > row) continue;
                  t.emplace_back(row, col, row == col ? 100.0 : -1.0 / (1 + p + q));
                }
            }
  const Index n = 3 * static_cast<Index>(m) * m * m;
  SparseMatrix L(n, n);
  L.setFromTriplets(t.begin(), t.end());
  L.makeCompressed();
  return L;
}

int suitesparse_allocations = 0;
void* counting_malloc(size_t size) {
  ++suitesparse_allocations;
  return std::malloc(size);
}
void* counting_calloc(size_t count, size_t size) {
  ++suitesparse_allocations;
  return std::calloc(count, size);
}
void* counting_realloc(void* p, size_t size) {
  ++suitesparse_allocations;
  return std::realloc(p, size);
}

/// While it lives, SuiteSparse's (and so CHOLMOD's) allocations are counted. One thread only.
class CountSuiteSparseAllocations {
 public:
  CountSuiteSparseAllocations() : saved_(SuiteSparse_config) {
    suitesparse_allocations = 0;
    SuiteSparse_config.malloc_func = counting_malloc;
    SuiteSparse_config.calloc_func = counting_calloc;
    SuiteSparse_config.realloc_func = counting_realloc;
  }
  ~CountSuiteSparseAllocations() { SuiteSparse_config = saved_; }
  CountSuiteSparseAllocations(const CountSuiteSparseAllocations&) = delete;
  CountSuiteSparseAllocations& operator=(const CountSuiteSparseAllocations&) = delete;
  int allocations() const { return suitesparse_allocations; }

 private:
  SuiteSparse_config_struct saved_;
};

}  // namespace

TEST_CASE("SparseCholesky: CHOLMOD analyses running on several threads at once give the bits of one run alone") {
  const SparseMatrix A = grid_stencil_lower(12);
  const Vector b = Vector::LinSpaced(A.rows(), 1.0, 2.0);
  Vector alone;
  {
    SparseCholesky c;
    REQUIRE(c.compute(A) == LinearSolverStatus::kSuccess);
    REQUIRE(c.solve(b, alone) == LinearSolverStatus::kSuccess);
  }
  constexpr int kThreads = 4, kRounds = 4;
  int differing = 0;
  for (int round = 0; round < kRounds; ++round) {
    std::vector<Vector> x(kThreads);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        SparseCholesky c;
        if (c.compute(A) == LinearSolverStatus::kSuccess) c.solve(b, x[t]);
      });
    for (auto& th : threads) th.join();
    for (const Vector& xt : x) differing += !(xt.size() == alone.size() && (xt.array() == alone.array()).all());
  }
  CHECK(differing == 0);
}

TEST_CASE("SparseCholesky: CHOLMOD's solves after the first of a factorization allocate nothing and solve the system") {
  const SparseMatrix A = grid_stencil_lower(6);
  const SparseMatrix full = A.selfadjointView<Eigen::Lower>();
  const Vector b = Vector::LinSpaced(A.rows(), -1.0, 2.0);
  SparseCholesky c;
  REQUIRE(c.compute(A) == LinearSolverStatus::kSuccess);
  Vector first, x;
  REQUIRE(c.solve(b, first) == LinearSolverStatus::kSuccess);
  CHECK((full * first - b).norm() <= 1e-12 * b.norm());
  {
    CountSuiteSparseAllocations count;
    for (int k = 0; k < 3; ++k) REQUIRE(c.solve(b, x) == LinearSolverStatus::kSuccess);
    CHECK(count.allocations() == 0);
  }
  CHECK((x - first).norm() == 0.0);
  // A refactorization with other values keeps the solution and workspace, and solves the new system.
  const SparseMatrix twice = 2.0 * A;
  REQUIRE(c.factorize(twice) == LinearSolverStatus::kSuccess);
  REQUIRE(c.solve(b, x) == LinearSolverStatus::kSuccess);
  CHECK((2.0 * (full * x) - b).norm() <= 1e-12 * b.norm());
  // b and x may be one vector.
  Vector y = b;
  REQUIRE(c.solve(y, y) == LinearSolverStatus::kSuccess);
  CHECK((y - x).norm() == 0.0);
  // A new pattern (a new analysis, a new CHOLMOD object) frees the old workspace and solves again.
  const SparseMatrix B = grid_stencil_lower(4);
  const Vector b2 = Vector::Ones(B.rows());
  REQUIRE(c.compute(B) == LinearSolverStatus::kSuccess);
  REQUIRE(c.solve(b2, x) == LinearSolverStatus::kSuccess);
  CHECK((Eigen::SparseMatrix<double>(B.selfadjointView<Eigen::Lower>()) * x - b2).norm() <= 1e-12 * b2.norm());
}
