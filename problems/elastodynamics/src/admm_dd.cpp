#include "dd_opt/elastodynamics/admm_dd.hpp"

#include "dd_opt/linear/blas_threads.hpp"

#include <Eigen/SparseCore>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dd_opt::elastodynamics {

namespace {

/// Value index of entry (row, col), row ≥ col, of a compressed lower-triangular matrix; −1 if absent.
Index entry_index(const SparseMatrix& A, Index row, Index col) {
  const Index* inner = A.innerIndexPtr();
  const Index* begin = inner + A.outerIndexPtr()[col];
  const Index* end = inner + A.outerIndexPtr()[col + 1];
  const Index* it = std::lower_bound(begin, end, row);
  return (it != end && *it == row) ? static_cast<Index>(it - inner) : -1;
}

}  // namespace

/// Everything one subdomain owns. Local DOF j of a subdomain is `subdomains[s].dofs[j]`; local
/// node k has DOFs k·d + c.
template <class Model, int d>
struct AdmmDd<Model, d>::Part {
  static constexpr int kNodes = d + 1;
  static constexpr int kLocal = kNodes * d;
  static constexpr int kLower = kLocal * (kLocal + 1) / 2;

  Index s = 0;
  std::vector<double> mass;          // partial mass per local node
  std::vector<double> missing_mass;  // mᵥ − mᵥⁱ per local node (0 off the interface)
  SparseMatrix A;                    // lower, DOT's subdomain pattern; values Hᵢ^local + Wᵢ
  std::vector<Index> a_diagonal;     // A value index of (j, j)
  std::vector<std::array<Index, kNodes>> own_nodes;  // local node of each stencil node, own elements
  std::vector<Index> own_scatter;    // kLower A value indices per own element
  // Interface: local DOFs of nodes held by several subdomains.
  std::vector<Index> iface;            // local DOF of each interface unknown, increasing
  std::vector<Index> iface_consensus;  // its consensus index
  SparseMatrix W;                      // lower, on the interface unknowns; values Kᵢ
  std::vector<Index> w_diagonal;       // W value index of (k, k)
  std::vector<Index> w_to_a, w_to_c;   // W value → A value, → consensus value
  std::vector<Index> missing;          // elements not in Eᵢ touching Sᵢ
  std::vector<Index> missing_scatter;  // kLower W value indices (−1: a pair outside Sᵢ) per missing element
  SparseCholesky solver;
  // ADMM state.
  Vector x, u, g, p, trial, xhat, z_local, w_r;
  double f = 0.0;
  double alpha = 1.0;
  int evaluations = 0;
  bool failed = false;

  explicit Part(LinearSolverType type) : solver(type) {}
};

template <class Model, int d>
AdmmDd<Model, d>::~AdmmDd() = default;
template <class Model, int d>
AdmmDd<Model, d>::AdmmDd(AdmmDd&&) noexcept = default;

template <class Model, int d>
AdmmDd<Model, d>::AdmmDd(const Objective& objective, Decomposition decomposition, std::vector<Vector> local_masses,
                         AdmmDdOptions options)
    : objective_(objective),
      decomposition_(std::move(decomposition)),
      options_(std::move(options)),
      consensus_solver_(options_.linear_solver) {
  auto fail = [](const std::string& m) { throw std::invalid_argument("ADMM-DD: " + m); };
  std::string error;
  if (!options_.validate(&error)) fail(error);
  const Index n = objective_.num_nodes();
  const Index ns = decomposition_.num_subdomains();
  const auto& elastic = objective_.template term<1>();
  const Index m = elastic.num_elements();
  if (ns < 1) fail("the decomposition has no subdomains (need at least 1)");
  if (decomposition_.num_nodes != n || decomposition_.dofs_per_node != d)
    fail("the decomposition has " + std::to_string(decomposition_.num_nodes) + " nodes with " +
         std::to_string(decomposition_.dofs_per_node) + " DOFs, the objective " + std::to_string(n) + " with " +
         std::to_string(d));
  // Every element in exactly one subdomain (an overlapping decomposition of the elastic term).
  std::vector<Index> element_part(static_cast<size_t>(m), -1);
  for (Index s = 0; s < ns; ++s)
    for (Index e : decomposition_.subdomains[s].elements) {
      if (e < 0 || e >= m) fail("subdomain " + std::to_string(s) + " lists element " + std::to_string(e));
      if (element_part[e] != -1) fail("element " + std::to_string(e) + " is in two subdomains");
      element_part[e] = s;
    }
  for (Index e = 0; e < m; ++e)
    if (element_part[e] == -1) fail("element " + std::to_string(e) + " is in no subdomain");
  // Partial masses add up to the inertia weights (so Σᵢ Eᵢ = E).
  if (static_cast<Index>(local_masses.size()) != ns)
    fail(std::to_string(local_masses.size()) + " local mass vectors for " + std::to_string(ns) + " subdomains");
  const auto& masses = objective_.template term<0>().weights();
  std::vector<double> mass_sum(static_cast<size_t>(n), 0.0);
  double max_mass = 0.0;
  for (double v : masses) max_mass = std::max(max_mass, std::abs(v));
  for (Index s = 0; s < ns; ++s) {
    const auto& nodes = decomposition_.subdomains[s].nodes;
    if (local_masses[s].size() != static_cast<Eigen::Index>(nodes.size()))
      fail("subdomain " + std::to_string(s) + ": " + std::to_string(local_masses[s].size()) + " local masses for " +
           std::to_string(nodes.size()) + " nodes");
    for (size_t k = 0; k < nodes.size(); ++k) {
      const double v = local_masses[s][static_cast<Eigen::Index>(k)];
      if (!(v >= 0.0) || !std::isfinite(v)) fail("local masses must be finite and >= 0");
      mass_sum[nodes[k]] += v;
    }
  }
  for (Index v = 0; v < n; ++v)
    if (std::abs(mass_sum[v] - masses[v]) > 1e-9 * std::max(max_mass, 1e-300))
      fail("the local masses of node " + std::to_string(v) + " sum to " + std::to_string(mass_sum[v]) +
           ", its mass is " + std::to_string(masses[v]));

  // Node → elements (for the missing elements of each subdomain).
  std::vector<Index> node_offsets(static_cast<size_t>(n) + 1, 0), node_elements;
  for (Index e = 0; e < m; ++e)
    for (Index v : elastic.element_nodes(e)) ++node_offsets[v + 1];
  for (Index v = 0; v < n; ++v) node_offsets[v + 1] += node_offsets[v];
  node_elements.resize(node_offsets.back());
  {
    std::vector<Index> fill(node_offsets.begin(), node_offsets.end() - 1);
    for (Index e = 0; e < m; ++e)
      for (Index v : elastic.element_nodes(e)) node_elements[fill[v]++] = e;
  }
  // Consensus unknowns: every DOF of an interface node.
  std::vector<Index> consensus_of(static_cast<size_t>(n) * d, -1);
  for (Index v = 0; v < n; ++v)
    if (decomposition_.multiplicity[v] > 1)
      for (int c = 0; c < d; ++c) {
        consensus_of[static_cast<size_t>(v) * d + c] = static_cast<Index>(interface_dofs_.size());
        interface_dofs_.push_back(v * d + c);
      }

  // DOT's subdomain patterns (principal submatrices of the global Hessian pattern) hold both the
  // own elements' couplings and Kᵢ's.
  const SubdomainMatrices patterns(objective_.hessian_pattern(), decomposition_, backend_);
  parts_.resize(ns);
  for (Index s = 0; s < ns; ++s) parts_[s] = std::make_unique<Part>(options_.linear_solver);
  backend_.for_each_subdomain(ns, [&](Index s) {
    Part& p = *parts_[s];
    const Subdomain& sd = decomposition_.subdomains[s];
    const Index nl = static_cast<Index>(sd.nodes.size());
    p.s = s;
    p.A = patterns.matrix(s);
    std::vector<Index> local_node(static_cast<size_t>(n), -1);
    for (Index k = 0; k < nl; ++k) local_node[sd.nodes[k]] = k;
    p.mass.resize(nl);
    p.missing_mass.assign(nl, 0.0);
    for (Index k = 0; k < nl; ++k) {
      p.mass[k] = local_masses[s][k];
      if (decomposition_.multiplicity[sd.nodes[k]] > 1) p.missing_mass[k] = masses[sd.nodes[k]] - p.mass[k];
    }
    p.a_diagonal.resize(static_cast<size_t>(nl) * d);
    for (Index j = 0; j < nl * d; ++j) p.a_diagonal[j] = entry_index(p.A, j, j);
    // Own elements: local stencils and scatter into A.
    auto scatter_pairs = [&](const std::array<Index, Part::kNodes>& ln, auto&& target) {
      for (int i = 0; i < Part::kLocal; ++i)
        for (int j = 0; j <= i; ++j) {
          const Index a = ln[i / d], b = ln[j / d];
          if (a < 0 || b < 0) {
            target(-1, -1);
            continue;
          }
          const Index li = a * d + i % d, lj = b * d + j % d;
          target(std::max(li, lj), std::min(li, lj));
        }
    };
    p.own_nodes.reserve(sd.elements.size());
    p.own_scatter.reserve(sd.elements.size() * Part::kLower);
    for (Index e : sd.elements) {
      std::array<Index, Part::kNodes> ln;
      const auto nodes = elastic.element_nodes(e);
      for (int a = 0; a < Part::kNodes; ++a) ln[a] = local_node[nodes[a]];
      p.own_nodes.push_back(ln);
      scatter_pairs(ln, [&](Index r, Index c) { p.own_scatter.push_back(entry_index(p.A, r, c)); });
    }
    // Interface unknowns and W's pattern: A's pattern restricted to them.
    std::vector<Index> iface_of(static_cast<size_t>(nl) * d, -1);
    for (Index j = 0; j < nl * d; ++j)
      if (decomposition_.multiplicity[sd.nodes[j / d]] > 1) {
        iface_of[j] = static_cast<Index>(p.iface.size());
        p.iface.push_back(j);
        p.iface_consensus.push_back(consensus_of[sd.dofs[j]]);
      }
    const Index ni = static_cast<Index>(p.iface.size());
    std::vector<Index> outer(static_cast<size_t>(ni) + 1, 0), inner;
    for (Index k = 0; k < ni; ++k) {
      const Index col = p.iface[k];
      for (Index q = p.A.outerIndexPtr()[col]; q < p.A.outerIndexPtr()[col + 1]; ++q) {
        const Index row = p.A.innerIndexPtr()[q];
        if (iface_of[row] < 0) continue;
        inner.push_back(iface_of[row]);
        p.w_to_a.push_back(q);
      }
      outer[k + 1] = static_cast<Index>(inner.size());
    }
    p.W.resize(ni, ni);
    p.W.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
    std::copy(outer.begin(), outer.end(), p.W.outerIndexPtr());
    std::copy(inner.begin(), inner.end(), p.W.innerIndexPtr());
    std::fill(p.W.valuePtr(), p.W.valuePtr() + inner.size(), 0.0);
    p.w_diagonal.resize(ni);
    for (Index k = 0; k < ni; ++k) p.w_diagonal[k] = entry_index(p.W, k, k);
    // Missing elements: not in Eᵢ, touching an (interface) node of Sᵢ.
    for (Index k = 0; k < nl; ++k) {
      const Index v = sd.nodes[k];
      if (decomposition_.multiplicity[v] < 2) continue;
      for (Index q = node_offsets[v]; q < node_offsets[v + 1]; ++q)
        if (element_part[node_elements[q]] != s) p.missing.push_back(node_elements[q]);
    }
    std::sort(p.missing.begin(), p.missing.end());
    p.missing.erase(std::unique(p.missing.begin(), p.missing.end()), p.missing.end());
    p.missing_scatter.reserve(p.missing.size() * Part::kLower);
    for (Index e : p.missing) {
      std::array<Index, Part::kNodes> ln;
      const auto nodes = elastic.element_nodes(e);
      for (int a = 0; a < Part::kNodes; ++a) ln[a] = local_node[nodes[a]];
      scatter_pairs(ln, [&](Index r, Index c) {
        // A missing element's nodes in Sᵢ are interface nodes (they also belong to its subdomain).
        p.missing_scatter.push_back(r < 0 ? -1 : entry_index(p.W, iface_of[r], iface_of[c]));
      });
    }
  });

  // Consensus pattern: the union of the Wᵢ patterns on the interface unknowns, plus the diagonal.
  const Index nc = static_cast<Index>(interface_dofs_.size());
  std::vector<Eigen::Triplet<double, Index>> triplets;
  for (Index k = 0; k < nc; ++k) triplets.emplace_back(k, k, 1.0);
  for (const auto& part : parts_) {
    const Part& p = *part;
    for (Index col = 0; col < p.W.cols(); ++col)
      for (Index q = p.W.outerIndexPtr()[col]; q < p.W.outerIndexPtr()[col + 1]; ++q)
        triplets.emplace_back(p.iface_consensus[p.W.innerIndexPtr()[q]], p.iface_consensus[col], 1.0);
  }
  consensus_.resize(nc, nc);
  consensus_.setFromTriplets(triplets.begin(), triplets.end());
  consensus_.makeCompressed();
  for (const auto& part : parts_) {
    Part& p = *part;
    p.w_to_c.resize(static_cast<size_t>(p.W.nonZeros()));
    for (Index col = 0; col < p.W.cols(); ++col)
      for (Index q = p.W.outerIndexPtr()[col]; q < p.W.outerIndexPtr()[col + 1]; ++q)
        p.w_to_c[q] = entry_index(consensus_, p.iface_consensus[p.W.innerIndexPtr()[q]], p.iface_consensus[col]);
  }
}

template <class Model, int d>
double AdmmDd<Model, d>::local_value(const Part& p, const Vector& xl, Vector* g, double* H) const {
  const Subdomain& sd = decomposition_.subdomains[p.s];
  const auto& fixed = objective_.fixed_dofs();
  const auto& elastic = objective_.template term<1>();
  const Vector& x_tilde = objective_.template term<0>().targets();
  const double w0 = objective_.weight(0), w1 = objective_.weight(1);
  const Index nl = static_cast<Index>(sd.nodes.size());
  if (g) g->setZero(xl.size());
  if (H) std::fill(H, H + p.A.nonZeros(), 0.0);
  double inertia = 0.0;
  for (Index k = 0; k < nl; ++k) {
    const double mk = w0 * p.mass[k];
    for (int c = 0; c < d; ++c) {
      const Index j = k * d + c;
      const double r = xl[j] - x_tilde[static_cast<Eigen::Index>(sd.nodes[k]) * d + c];
      inertia += 0.5 * mk * r * r;
      if (g) (*g)[j] += mk * r;
      if (H) H[p.a_diagonal[j]] += mk;
    }
  }
  double elastic_sum = 0.0;
  typename isotropic::SimplexEnergy<Model, d>::ElementVector xe, ge;
  typename isotropic::SimplexEnergy<Model, d>::ElementMatrix He;
  for (size_t q = 0; q < sd.elements.size(); ++q) {
    const auto& ln = p.own_nodes[q];
    for (int a = 0; a < Part::kNodes; ++a) xe.template segment<d>(a * d) = xl.template segment<d>(ln[a] * d);
    const double v = elastic.eval(sd.elements[q], xe, g ? &ge : nullptr, H ? &He : nullptr);
    if (!std::isfinite(v)) return std::numeric_limits<double>::infinity();
    elastic_sum += v;
    if (g)
      for (int a = 0; a < Part::kNodes; ++a) g->template segment<d>(ln[a] * d) += w1 * ge.template segment<d>(a * d);
    if (H) {
      const Index* sc = &p.own_scatter[q * Part::kLower];
      int k = 0;
      for (int i = 0; i < Part::kLocal; ++i)
        for (int j = 0; j <= i; ++j) H[sc[k++]] += w1 * He(i, j);
    }
  }
  // Fixed DOFs: zero gradient, identity rows and columns (as the global objective does).
  if (g)
    for (Index j = 0; j < nl * d; ++j)
      if (fixed[sd.dofs[j]]) (*g)[j] = 0.0;
  if (H)
    for (Index col = 0; col < nl * d; ++col)
      for (Index q = p.A.outerIndexPtr()[col]; q < p.A.outerIndexPtr()[col + 1]; ++q) {
        const Index row = p.A.innerIndexPtr()[q];
        if (fixed[sd.dofs[row]] || fixed[sd.dofs[col]]) H[q] = row == col ? 1.0 : 0.0;
      }
  return inertia + w1 * elastic_sum;
}

template <class Model, int d>
double AdmmDd<Model, d>::augmented_value(const Part& p, const Vector& xl, const Vector& z_local, Vector* g,
                                         double* H) const {
  double f = local_value(p, xl, g, H);
  if (!std::isfinite(f) || p.iface.empty()) return f;
  const Index ni = static_cast<Index>(p.iface.size());
  Vector r(ni);
  for (Index k = 0; k < ni; ++k) r[k] = xl[p.iface[k]] - z_local[k] + p.u[k];
  const Vector wr = p.W.template selfadjointView<Eigen::Lower>() * r;
  f += 0.5 * r.dot(wr);
  if (g)
    for (Index k = 0; k < ni; ++k) (*g)[p.iface[k]] += wr[k];
  if (H)
    for (Index q = 0; q < p.W.nonZeros(); ++q) H[p.w_to_a[q]] += p.W.valuePtr()[q];
  return f;
}

template <class Model, int d>
LinearSolverStatus AdmmDd<Model, d>::refresh_weights(const Vector& x, PhaseTimes& t) {
  weights_valid_ = false;
  if (x.size() != objective_.num_dofs()) return LinearSolverStatus::kInvalidInput;
  const auto& fixed = objective_.fixed_dofs();
  const auto& elastic = objective_.template term<1>();
  const double w0 = objective_.weight(0), w1 = objective_.weight(1);
  std::atomic<bool> finite{true};
  {
    Stopwatch sw;
    backend_.for_each_subdomain(decomposition_.num_subdomains(), [&](Index s) {
      Part& p = *parts_[s];
      const Subdomain& sd = decomposition_.subdomains[s];
      double* W = p.W.valuePtr();
      std::fill(W, W + p.W.nonZeros(), 0.0);
      typename isotropic::SimplexEnergy<Model, d>::ElementMatrix He;
      for (size_t q = 0; q < p.missing.size(); ++q) {
        const Index e = p.missing[q];
        const double v = elastic.eval(e, gather_element(elastic, e, x), nullptr, &He);
        if (!std::isfinite(v) || !He.allFinite()) {
          finite = false;
          continue;
        }
        const Index* sc = &p.missing_scatter[q * Part::kLower];
        int k = 0;
        for (int i = 0; i < Part::kLocal; ++i)
          for (int j = 0; j <= i; ++j, ++k)
            if (sc[k] >= 0) W[sc[k]] += w1 * He(i, j);
      }
      for (size_t k = 0; k < p.iface.size(); ++k) W[p.w_diagonal[k]] += w0 * p.missing_mass[p.iface[k] / d];
      // Fixed DOFs take no part in the consensus: zero rows and columns.
      for (Index col = 0; col < p.W.cols(); ++col)
        for (Index q = p.W.outerIndexPtr()[col]; q < p.W.outerIndexPtr()[col + 1]; ++q)
          if (fixed[sd.dofs[p.iface[p.W.innerIndexPtr()[q]]]] || fixed[sd.dofs[p.iface[col]]]) W[q] = 0.0;
    });
    t.hessian += sw.seconds();
  }
  if (!finite) return LinearSolverStatus::kNumericalIssue;
  weights_fixed_ = fixed;
  if (interface_dofs_.empty()) {
    weights_valid_ = true;
    return LinearSolverStatus::kSuccess;
  }
  // Σᵢ PᵢᵀWᵢPᵢ, summed in subdomain order (deterministic); identity rows on fixed DOFs.
  double* C = consensus_.valuePtr();
  std::fill(C, C + consensus_.nonZeros(), 0.0);
  for (const auto& part : parts_)
    for (Index q = 0; q < part->W.nonZeros(); ++q) C[part->w_to_c[q]] += part->W.valuePtr()[q];
  for (Index k = 0; k < static_cast<Index>(interface_dofs_.size()); ++k)
    if (fixed[interface_dofs_[k]]) C[entry_index(consensus_, k, k)] = 1.0;
  Stopwatch sw;
  const LinearSolverStatus st = consensus_solver_.compute(consensus_);
  t.factorization += sw.seconds();
  ++factorizations_;
  weights_valid_ = st == LinearSolverStatus::kSuccess;
  return st;
}

template <class Model, int d>
SolverSummary AdmmDd<Model, d>::solve(Vector& x) {
  SolveBook book("admm-dd", options_.stopping, options_.callback, options_.keep_records);
  SolverSummary& summary = book.summary;
  summary.options = options_.record();
  if (!validate_solve(options_, objective_, x, summary)) return summary;
  const int factorizations_before = factorizations_;
  auto finish = [&]() {
    summary.factorizations = factorizations_ - factorizations_before;
    return book.finish();
  };
  Vector g;
  double f;
  if (!book.start(objective_, x, g, f)) return finish();
  const auto& fixed = objective_.fixed_dofs();
  if (options_.weight_refresh == AdmmDdWeightRefresh::kStartOfSolve || !weights_valid_ || weights_fixed_ != fixed) {
    const LinearSolverStatus st = refresh_weights(x, summary.time);
    if (st != LinearSolverStatus::kSuccess) {
      summary.termination = TerminationType::kLinearSolverFailed;
      summary.message = "building the interface weights or factorizing the consensus matrix failed: " +
                        std::string(to_string(st));
      return finish();
    }
  }

  // xᵢ = Pᵢ x₀, z = x₀ on the interface, uᵢ = 0.
  const Index ns = decomposition_.num_subdomains();
  const Index nc = static_cast<Index>(interface_dofs_.size());
  Vector z(nc), b(nc), z_new;
  for (Index k = 0; k < nc; ++k) z[k] = x[interface_dofs_[k]];
  for (auto& part : parts_) {
    Part& p = *part;
    const auto& dofs = decomposition_.subdomains[p.s].dofs;
    p.x.resize(static_cast<Eigen::Index>(dofs.size()));
    for (size_t j = 0; j < dofs.size(); ++j) p.x[j] = x[dofs[j]];
    p.u.setZero(static_cast<Eigen::Index>(p.iface.size()));
    p.z_local.resize(p.u.size());
    for (size_t k = 0; k < p.iface.size(); ++k) p.z_local[k] = z[p.iface_consensus[k]];
  }
  const double rho = options_.relaxation;
  Vector x_new, g_new;
  for (int it = 1; book.running(it); ++it) {
    Stopwatch iteration_time;
    IterationRecord rec;
    rec.iteration = it;
    PhaseTimes& t = rec.time;
    const bool refactor = (it - 1) % options_.local_refactor_interval == 0;
    std::atomic<bool> failed{false};
    // 1. Local projected-Newton steps: assemble (and refactorize), solve, line search.
    {
      const ScopedSingleThreadedBlas single_threaded_blas;  // subdomains run in parallel instead
      if (refactor) {
        Stopwatch sw;
        backend_.for_each_subdomain(ns, [&](Index s) {
          Part& p = *parts_[s];
          p.f = augmented_value(p, p.x, p.z_local, &p.g, p.A.valuePtr());
          p.failed = !std::isfinite(p.f);
        });
        t.hessian += sw.seconds();
        Stopwatch sf;
        backend_.for_each_subdomain(ns, [&](Index s) {
          Part& p = *parts_[s];
          if (!p.failed) p.failed = p.solver.compute(p.A) != LinearSolverStatus::kSuccess;
          if (p.failed) failed = true;
        });
        t.factorization += sf.seconds();
        factorizations_ += static_cast<int>(ns);
      }
      if (!failed) {
        Stopwatch sw;
        backend_.for_each_subdomain(ns, [&](Index s) {
          Part& p = *parts_[s];
          if (!refactor) p.f = augmented_value(p, p.x, p.z_local, &p.g, nullptr);
          p.failed = !std::isfinite(p.f) || p.solver.solve(p.g, p.p) != LinearSolverStatus::kSuccess;
          if (p.failed) failed = true;
          p.p = -p.p;
        });
        t.direction += sw.seconds();
      }
      if (!failed) {
        Stopwatch sw;
        backend_.for_each_subdomain(ns, [&](Index s) {
          Part& p = *parts_[s];
          p.evaluations = 0;
          p.alpha = 0.0;
          if (!(p.g.squaredNorm() > 0.0)) return;  // already stationary
          double alpha = 1.0;
          for (int h = 0; h <= options_.max_local_halvings; ++h, alpha *= 0.5) {
            p.trial = p.x + alpha * p.p;
            ++p.evaluations;
            const double ft = augmented_value(p, p.trial, p.z_local, nullptr, nullptr);
            if (std::isfinite(ft) && ft <= p.f) {
              p.x.swap(p.trial);
              p.alpha = alpha;
              break;
            }
          }
        });
        t.line_search += sw.seconds();
      }
    }
    if (failed) {
      book.fail(it, rec, iteration_time.seconds(), TerminationType::kLinearSolverFailed,
                "ADMM iteration " + std::to_string(it) +
                    ": a subdomain's local energy is not finite or its factorization failed");
      break;
    }
    // 2. Consensus with over-relaxation, 3. dual update.
    bool ok = true;
    {
      Stopwatch sw;
      if (nc > 0) {
        b.setZero();
        for (Index s = 0; s < ns; ++s) {  // subdomain order: deterministic sums
          if (!backend_.owns(s)) continue;
          Part& p = *parts_[s];
          const Index ni = static_cast<Index>(p.iface.size());
          p.xhat.resize(ni);
          for (Index k = 0; k < ni; ++k) p.xhat[k] = rho * p.x[p.iface[k]] + (1.0 - rho) * p.z_local[k];
          p.w_r = p.W.template selfadjointView<Eigen::Lower>() * (p.xhat + p.u);
          for (Index k = 0; k < ni; ++k) b[p.iface_consensus[k]] += p.w_r[k];
        }
        backend_.merge_sum(b);
        for (Index k = 0; k < nc; ++k)
          if (fixed[interface_dofs_[k]]) b[k] = x[interface_dofs_[k]];
        ok = consensus_solver_.solve(b, z_new) == LinearSolverStatus::kSuccess && z_new.allFinite();
        if (ok) {
          z.swap(z_new);
          backend_.for_each_subdomain(ns, [&](Index s) {
            Part& p = *parts_[s];
            for (size_t k = 0; k < p.iface.size(); ++k) p.z_local[k] = z[p.iface_consensus[k]];
            p.u += p.xhat - p.z_local;
          });
        }
      }
      // 4. The global iterate: consensus on the interface, the local copy elsewhere.
      x_new = x;
      if (ok) {
        for (Index k = 0; k < nc; ++k) x_new[interface_dofs_[k]] = z[k];
        backend_.for_each_subdomain(ns, [&](Index s) {
          const Part& p = *parts_[s];
          const Subdomain& sd = decomposition_.subdomains[s];
          for (size_t j = 0; j < sd.dofs.size(); ++j)
            if (decomposition_.multiplicity[sd.nodes[j / d]] == 1) x_new[sd.dofs[j]] = p.x[j];
        });
      }
      t.direction += sw.seconds();
    }
    double f_new = 0.0;
    if (!admm_evaluate_iterate(objective_, ok, x_new, f_new, g_new, it, rec, iteration_time, book)) break;
    double min_alpha = 1.0;
    for (const auto& part : parts_) {
      rec.line_search_evaluations += part->evaluations;
      if (part->g.squaredNorm() > 0.0) min_alpha = std::min(min_alpha, part->alpha);
    }
    rec.step = min_alpha;
    admm_accept_iterate(x, x_new, g, g_new, f, f_new, rec, iteration_time, book);
  }
  // The original refreshes the weights at the end of every time step, for the next one. If that
  // fails, the next solve retries at its start point.
  if (options_.weight_refresh == AdmmDdWeightRefresh::kEndOfSolve) refresh_weights(x, summary.time);
  return finish();
}

template <class Model, int d>
SparseMatrix AdmmDd<Model, d>::interface_weight(Index s) const {
  const Part& p = *parts_.at(static_cast<size_t>(s));
  SparseMatrix K = p.A;
  std::fill(K.valuePtr(), K.valuePtr() + K.nonZeros(), 0.0);
  for (Index q = 0; q < p.W.nonZeros(); ++q) K.valuePtr()[p.w_to_a[q]] = p.W.valuePtr()[q];
  return K;
}

template <class Model, int d>
SparseMatrix AdmmDd<Model, d>::local_hessian(Index s, const Vector& x) const {
  const Part& p = *parts_.at(static_cast<size_t>(s));
  const auto& dofs = decomposition_.subdomains[s].dofs;
  Vector xl(static_cast<Eigen::Index>(dofs.size())), g;
  for (size_t j = 0; j < dofs.size(); ++j) xl[j] = x[dofs[j]];
  SparseMatrix H = p.A;
  local_value(p, xl, &g, H.valuePtr());
  return H;
}

template <class Model, int d>
std::unique_ptr<Method<TimeStepObjective<Model, d>>> make_admm_dd_method(const TimeStepObjective<Model, d>& objective,
                                                                         Decomposition decomposition,
                                                                         std::vector<Vector> local_masses,
                                                                         const SolverOptions& options,
                                                                         LinearSolverType linear_solver) {
  AdmmDdOptions o = admm_options_from<AdmmDdOptions>(options);
  o.linear_solver = linear_solver;
  return std::make_unique<SolverMethod<TimeStepObjective<Model, d>, AdmmDd<Model, d>>>(
      "admm-dd", AdmmDd<Model, d>(objective, std::move(decomposition), std::move(local_masses), std::move(o)));
}

#define DD_OPT_INSTANTIATE_ADMM_DD(MODEL, D)                                                                  \
  template class AdmmDd<MODEL, D>;                                                                            \
  template std::unique_ptr<Method<TimeStepObjective<MODEL, D>>> make_admm_dd_method<MODEL, D>(                \
      const TimeStepObjective<MODEL, D>&, Decomposition, std::vector<Vector>, const SolverOptions&,           \
      LinearSolverType);

DD_OPT_ELASTODYNAMICS_MODELS(DD_OPT_INSTANTIATE_ADMM_DD)

#undef DD_OPT_INSTANTIATE_ADMM_DD

}  // namespace dd_opt::elastodynamics
