#pragma once
/// @file
/// Finite-difference checks of element energies and objectives.
///
/// - The gradient is compared with central differences of the value.
/// - Where the energy exposes its exact Hessian (`exact_hessian`), that Hessian is compared with
///   central differences of the gradient.
/// - The projected Hessian returned by `eval` is checked to be symmetric and positive
///   semi-definite, and, where the exact Hessian is PSD, equal to it.
///
/// Errors are measured norm-wise: `‖a − b‖ ≤ rtol · max(‖a‖, ‖b‖) + atol`.

#include "dd_opt/energy/element_energy.hpp"
#include "dd_opt/linear/eigenvalues.hpp"
#include "dd_opt/objective/objective.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <sstream>
#include <string>

namespace dd_opt {

struct FiniteDifferenceOptions {
  /// Relative step: each coordinate is perturbed by `step · max(1, |x_i|)`.
  double step = 1e-6;
  double relative_tolerance = 1e-5;
  double absolute_tolerance = 1e-8;
  /// Negative eigenvalues of the projected Hessian down to `-psd_tolerance · ‖H‖` are accepted.
  double psd_tolerance = 1e-10;
};

struct FiniteDifferenceReport {
  bool gradient_ok = true;
  bool hessian_ok = true;            ///< exact Hessian against differences of the gradient
  bool projected_hessian_ok = true;  ///< projected Hessian symmetric PSD (and exact where exact is PSD)
  bool hessian_checked = false;      ///< whether an exact Hessian was available
  double gradient_error = 0.0;       ///< ‖g − g_fd‖ / max(‖g‖, ‖g_fd‖, tiny)
  double hessian_error = 0.0;
  double min_projected_eigenvalue = 0.0;
  std::string message;
  bool ok() const { return gradient_ok && hessian_ok && projected_hessian_ok; }
};

namespace detail {
inline bool close_enough(double err_abs, double scale, const FiniteDifferenceOptions& o) {
  return err_abs <= o.relative_tolerance * scale + o.absolute_tolerance;
}
inline double relative(double err_abs, double scale) { return err_abs / std::max(scale, 1e-300); }
}  // namespace detail

namespace detail {

/// The element derivatives gathered by `check_element_derivatives`, as dynamic-size matrices:
/// the comparisons below are compiled once per translation unit, not once per element size, and
/// their eigenvalues are `dd_opt::linear`'s (`symmetric_eigen`, compiled once).
struct ElementDerivativeSamples {
  Eigen::VectorXd gradient;              ///< from `eval`
  Eigen::MatrixXd projected_hessian;     ///< from `eval`
  Eigen::VectorXd gradient_fd;           ///< central differences of the value
  Eigen::MatrixXd hessian_fd;            ///< central differences of the gradient
  const Eigen::MatrixXd* exact_hessian;  ///< `exact_hessian`, or null where the energy has none
};

inline FiniteDifferenceReport compare_element_derivatives(const ElementDerivativeSamples& s,
                                                          const FiniteDifferenceOptions& options) {
  FiniteDifferenceReport report;
  std::ostringstream msg;
  const Eigen::VectorXd& g = s.gradient;
  const Eigen::MatrixXd& Hp = s.projected_hessian;
  const double gscale = std::max(g.norm(), s.gradient_fd.norm());
  const double gerr = (g - s.gradient_fd).norm();
  report.gradient_error = relative(gerr, gscale);
  report.gradient_ok = close_enough(gerr, gscale, options);
  if (!report.gradient_ok) msg << "gradient differs from finite differences by " << report.gradient_error << "; ";

  // Projected Hessian: finite, symmetric and PSD (the tests are written so that NaN fails them).
  const double hscale = std::max(Hp.norm(), 1e-300);
  const double asym = (Hp - Hp.transpose()).norm();
  report.min_projected_eigenvalue = symmetric_eigen(0.5 * (Hp + Hp.transpose()), false).values.minCoeff();
  if (!Hp.allFinite()) {
    report.projected_hessian_ok = false;
    msg << "projected Hessian is not finite; ";
  } else if (!(asym <= 1e-10 * hscale + options.absolute_tolerance)) {
    report.projected_hessian_ok = false;
    msg << "projected Hessian is not symmetric (" << asym << "); ";
  }
  if (Hp.allFinite() &&
      !(report.min_projected_eigenvalue >= -options.psd_tolerance * hscale - options.absolute_tolerance)) {
    report.projected_hessian_ok = false;
    msg << "projected Hessian has eigenvalue " << report.min_projected_eigenvalue << "; ";
  }

  if (s.exact_hessian) {
    const Eigen::MatrixXd& H = *s.exact_hessian;
    report.hessian_checked = true;
    const double scale = std::max(H.norm(), s.hessian_fd.norm());
    const double err = (H - s.hessian_fd).norm();
    report.hessian_error = relative(err, scale);
    report.hessian_ok = close_enough(err, scale, options);
    if (!report.hessian_ok) msg << "exact Hessian differs from finite differences by " << report.hessian_error << "; ";
    // Where the exact Hessian is already PSD, the projection must not change it.
    const double exact_min = symmetric_eigen(0.5 * (H + H.transpose()), false).values.minCoeff();
    if (exact_min > 1e-8 * std::max(H.norm(), 1e-300)) {
      const double diff = (H - Hp).norm();
      if (!close_enough(diff, std::max(H.norm(), 1e-300), options)) {
        report.projected_hessian_ok = false;
        msg << "projected Hessian differs from the exact one although the latter is PSD (" << diff << "); ";
      }
    }
  }
  report.message = msg.str();
  return report;
}

}  // namespace detail

/// Checks the derivatives of element `e` of `energy` at local DOFs `x`.
template <ElementEnergy E>
FiniteDifferenceReport check_element_derivatives(const E& energy, Index e, const ElementVector<E>& x,
                                                 const FiniteDifferenceOptions& options = {}) {
  constexpr int n = E::kNodes * E::kDofsPerNode;
  ElementVector<E> g;
  ElementMatrix<E> Hp;
  const double f0 = energy.eval(e, x, &g, &Hp);
  if (!std::isfinite(f0)) {
    FiniteDifferenceReport report;
    report.gradient_ok = false;
    report.message = "energy is not finite at the checked point";
    return report;
  }
  ElementVector<E> g_fd;
  ElementMatrix<E> H_fd;
  for (int i = 0; i < n; ++i) {
    const double hstep = options.step * std::max(1.0, std::abs(x[i]));
    ElementVector<E> xp = x, xm = x;
    xp[i] += hstep;
    xm[i] -= hstep;
    ElementVector<E> gp, gm;
    const double fp = energy.eval(e, xp, &gp, nullptr);
    const double fm = energy.eval(e, xm, &gm, nullptr);
    g_fd[i] = (fp - fm) / (2 * hstep);
    H_fd.col(i) = (gp - gm) / (2 * hstep);
  }
  Eigen::MatrixXd exact;
  if constexpr (HasExactHessian<E>) {
    ElementMatrix<E> H;
    energy.exact_hessian(e, x, H);
    exact = H;
  }
  return detail::compare_element_derivatives({g, Hp, g_fd, H_fd, HasExactHessian<E> ? &exact : nullptr}, options);
}

/// Checks every element of `energy` at the global state `x` (node-major); returns the first
/// failing report (with the element named in the message), or a passing one.
template <ElementEnergy E>
FiniteDifferenceReport check_energy_derivatives(const E& energy, const Vector& x,
                                                const FiniteDifferenceOptions& options = {}) {
  FiniteDifferenceReport worst;
  worst.min_projected_eigenvalue = std::numeric_limits<double>::infinity();
  for (Index e = 0; e < energy.num_elements(); ++e) {
    FiniteDifferenceReport r = check_element_derivatives(energy, e, gather_element(energy, e, x), options);
    if (!r.ok()) {
      r.message = "element " + std::to_string(e) + ": " + r.message;
      return r;
    }
    worst.hessian_checked = worst.hessian_checked || r.hessian_checked;
    worst.gradient_error = std::max(worst.gradient_error, r.gradient_error);
    worst.hessian_error = std::max(worst.hessian_error, r.hessian_error);
    worst.min_projected_eigenvalue = std::min(worst.min_projected_eigenvalue, r.min_projected_eigenvalue);
  }
  return worst;
}

/// Checks the gradient of a global objective against central differences of its value along
/// `num_directions` deterministic pseudo-random directions (directional derivatives). For an
/// objective with fixed DOFs (`fixed_dofs()`), the directions move the free DOFs only.
template <Objective P>
FiniteDifferenceReport check_objective_gradient(const P& objective, const Vector& x, int num_directions = 8,
                                                const FiniteDifferenceOptions& options = {}) {
  FiniteDifferenceReport report;
  Vector g;
  objective.value_gradient(x, g);
  const double xscale = std::max(1.0, x.cwiseAbs().maxCoeff());
  unsigned state = 12345u;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return (static_cast<double>(state >> 8) / static_cast<double>(1u << 24)) * 2.0 - 1.0;
  };
  for (int k = 0; k < num_directions; ++k) {
    Vector d(x.size());
    for (Eigen::Index i = 0; i < d.size(); ++i) d[i] = next();
    // Only free directions: the gradient is projected onto the free DOFs.
    if constexpr (HasFixedDofs<P>) {
      if (provides_fixed_dofs(objective)) {
        const auto& fixed = objective.fixed_dofs();
        for (Eigen::Index i = 0; i < d.size(); ++i)
          if (fixed[i]) d[i] = 0.0;
      }
    }
    const double hstep = options.step * xscale / std::max(d.norm(), 1e-300) * std::sqrt(double(d.size()));
    const double fd = (objective.value(x + hstep * d) - objective.value(x - hstep * d)) / (2 * hstep);
    const double an = g.dot(d);
    const double scale = std::max(std::abs(an), std::abs(fd));
    const double err = std::abs(an - fd);
    report.gradient_error = std::max(report.gradient_error, detail::relative(err, scale));
    if (!detail::close_enough(err, scale, options)) {
      report.gradient_ok = false;
      report.message = "directional derivative " + std::to_string(an) + " vs finite difference " + std::to_string(fd);
      return report;
    }
  }
  return report;
}

}  // namespace dd_opt
