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

int suitesparse_allocations = 0;  // calls that allocate or resize a block
int suitesparse_live_blocks = 0;  // blocks allocated and not freed since the count started
void* counting_malloc(size_t size) {
  ++suitesparse_allocations;
  void* p = std::malloc(size);
  if (p) ++suitesparse_live_blocks;
  return p;
}
void* counting_calloc(size_t count, size_t size) {
  ++suitesparse_allocations;
  void* p = std::calloc(count, size);
  if (p) ++suitesparse_live_blocks;
  return p;
}
void* counting_realloc(void* p, size_t size) {
  ++suitesparse_allocations;
  void* q = std::realloc(p, size);
  if (!p && q) ++suitesparse_live_blocks;  // realloc(NULL, n) allocates; otherwise the block moves
  return q;
}
void counting_free(void* p) {
  if (p) --suitesparse_live_blocks;
  std::free(p);
}

/// While it lives, SuiteSparse's (and so CHOLMOD's) allocation calls and the blocks they leave
/// allocated are counted. One thread only.
class CountSuiteSparseAllocations {
 public:
  CountSuiteSparseAllocations() {
    suitesparse_allocations = suitesparse_live_blocks = 0;
#if SUITESPARSE_MAIN_VERSION >= 7  // the configuration is behind accessors from SuiteSparse 7 on
    saved_ = {SuiteSparse_config_malloc_func_get(), SuiteSparse_config_calloc_func_get(),
              SuiteSparse_config_realloc_func_get(), SuiteSparse_config_free_func_get()};
#else
    saved_ = {SuiteSparse_config.malloc_func, SuiteSparse_config.calloc_func, SuiteSparse_config.realloc_func,
              SuiteSparse_config.free_func};
#endif
    install({counting_malloc, counting_calloc, counting_realloc, counting_free});
  }
  ~CountSuiteSparseAllocations() { install(saved_); }
  CountSuiteSparseAllocations(const CountSuiteSparseAllocations&) = delete;
  CountSuiteSparseAllocations& operator=(const CountSuiteSparseAllocations&) = delete;
  int allocations() const { return suitesparse_allocations; }
  int live_blocks() const { return suitesparse_live_blocks; }

 private:
  struct Functions {
    void* (*malloc_func)(size_t);
    void* (*calloc_func)(size_t, size_t);
    void* (*realloc_func)(void*, size_t);
    void (*free_func)(void*);
  };
  static void install(const Functions& f) {
#if SUITESPARSE_MAIN_VERSION >= 7
    SuiteSparse_config_malloc_func_set(f.malloc_func);
    SuiteSparse_config_calloc_func_set(f.calloc_func);
    SuiteSparse_config_realloc_func_set(f.realloc_func);
    SuiteSparse_config_free_func_set(f.free_func);
#else
    SuiteSparse_config.malloc_func = f.malloc_func;
    SuiteSparse_config.calloc_func = f.calloc_func;
    SuiteSparse_config.realloc_func = f.realloc_func;
    SuiteSparse_config.free_func = f.free_func;
#endif
  }
  Functions saved_{};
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

TEST_CASE("SparseCholesky: CHOLMOD's solves after the first since an analysis allocate nothing, refactorized too, and solve the system") {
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
  {
    CountSuiteSparseAllocations count;
    REQUIRE(c.solve(b, x) == LinearSolverStatus::kSuccess);
    CHECK(count.allocations() == 0);
  }
  CHECK((2.0 * (full * x) - b).norm() <= 1e-12 * b.norm());
  // b and x may be one vector.
  Vector y = b;
  REQUIRE(c.solve(y, y) == LinearSolverStatus::kSuccess);
  CHECK((y - x).norm() == 0.0);
}

TEST_CASE("SparseCholesky: CHOLMOD's kept solution and workspace are freed by a new analysis and by the destructor") {
  const SparseMatrix A = grid_stencil_lower(5), B = grid_stencil_lower(4);
  const Vector a = Vector::Ones(A.rows()), b = Vector::Ones(B.rows());
  Vector x;
  CountSuiteSparseAllocations count;
  {
    SparseCholesky c;
    REQUIRE(c.compute(A) == LinearSolverStatus::kSuccess);
    REQUIRE(c.solve(a, x) == LinearSolverStatus::kSuccess);
    REQUIRE(c.compute(B) == LinearSolverStatus::kSuccess);  // a new pattern: a new analysis
    REQUIRE(c.solve(b, x) == LinearSolverStatus::kSuccess);
    CHECK((Eigen::SparseMatrix<double>(B.selfadjointView<Eigen::Lower>()) * x - b).norm() <= 1e-12 * b.norm());
  }
  CHECK(count.allocations() > 0);
  CHECK(count.live_blocks() == 0);
}

TEST_CASE("SparseCholesky: factor_entries counts the factor a solve reads, and 0 without a factorization") {
  // A tridiagonal SPD matrix: L has no fill, so LDLᵀ stores n − 1 subdiagonal entries and n in D.
  const Index n = 50;
  std::vector<Eigen::Triplet<double, Index>> t;
  for (Index i = 0; i < n; ++i) {
    t.emplace_back(i, i, 4.0);
    if (i > 0) t.emplace_back(i, i - 1, -1.0);
  }
  SparseMatrix lower(n, n);
  lower.setFromTriplets(t.begin(), t.end());
  for (LinearSolverType type : {LinearSolverType::kEigenSimplicialLDLT, LinearSolverType::kCholmodSupernodal}) {
    CAPTURE(to_string(type));
    SparseCholesky solver(type);
    CHECK(solver.factor_entries() == 0);
    REQUIRE(solver.compute(lower) == LinearSolverStatus::kSuccess);
    if (type == LinearSolverType::kEigenSimplicialLDLT)
      CHECK(solver.factor_entries() == 2 * n - 1);
    else  // supernodes store dense rows × columns blocks: at least L's 2n − 1 entries, at most n²
      CHECK((solver.factor_entries() >= 2 * n - 1 && solver.factor_entries() <= n * n));
    // A failed factorization leaves none.
    SparseMatrix indefinite = lower;
    indefinite.coeffRef(n / 2, n / 2) = -4.0;
    CHECK(solver.factorize(indefinite) == LinearSolverStatus::kNotPositiveDefinite);
    CHECK(solver.factor_entries() == 0);
  }
}
