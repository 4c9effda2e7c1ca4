#pragma once
/// @file
/// Forward-mode automatic differentiation with fixed-size dense derivatives: `Dual<n, false>`
/// carries a value and its gradient with respect to `n` variables, `Dual<n, true>` also the
/// Hessian. Element energies have stencils of a few dozen DOFs at most, so the derivatives are
/// fixed-size Eigen objects on the stack, and a function written once, templated on its scalar
/// type, gives its value (`double`), value + gradient and value + gradient + Hessian.
///
/// ```cpp
/// template <class T> T f(const Eigen::Matrix<T, 2, 1>& x) { return sqrt(x.squaredNorm()) * x[0]; }
/// using D = dd_opt::Dual<2, true>;
/// const Eigen::Matrix<D, 2, 1> x = dd_opt::make_variables<D>(Eigen::Vector2d(3, 4));
/// const D y = f(x);   // y.value(), y.gradient(), y.hessian()
/// ```
///
/// Arithmetic: `+ − × ÷` between duals and with `double`, compound assignment, comparisons (on
/// values), and `sqrt cbrt exp log log1p pow sin cos tan asin acos atan atan2 sinh cosh tanh abs
/// square` (`abs` is differentiated as ±1 away from 0). Eigen matrices of duals work: `Dual`
/// registers `Eigen::NumTraits`, so products, `determinant()` (fixed sizes up to 4), `trace()`,
/// `squaredNorm()`, `norm()` are available.
///
/// Branching on a value (`if (x < 0)`) is allowed and differentiates the branch taken. Iterative
/// algorithms may run on values (`dd_opt::value_of`) and finish with a few steps in `T`: one
/// Newton step from a converged root gives exact first derivatives, two give exact second ones.
///
/// Why a type of its own: Eigen's `AutoDiffScalar` gives gradients, and its nested form (the
/// only way to get a Hessian from it) stores n vectors of n-vector scalars. On the 9-variable
/// fixed-corotational density (`bench_isotropic`) this type took 477 ns for the gradient and
/// 9.8 µs for the Hessian against 891 ns and 22.4 µs for Eigen's; it also stores only the lower
/// triangle of the Hessian. Ceres' `Jet` has no Hessian.

#include <Eigen/Core>
#include <Eigen/LU>  // determinant() of matrices of duals

#include <cmath>
#include <compare>
#include <type_traits>

namespace dd_opt {

template <int n, bool kWithHessian>
class Dual {
 public:
  static_assert(n >= 1, "a dual number needs at least one variable");
  static constexpr int kVariables = n;
  static constexpr bool kHasHessian = kWithHessian;
  using GradientType = Eigen::Matrix<double, n, 1>;
  using HessianType = Eigen::Matrix<double, n, n>;

  /// A constant (all derivatives zero). Implicit, so that `T(2.0)`, `x + 1.0` and Eigen's
  /// literals work as they do for `double`.
  Dual(double value = 0.0) : value_(value), gradient_(GradientType::Zero()) {  // NOLINT(google-explicit-constructor)
    if constexpr (kWithHessian) hessian_.setZero();
  }
  /// The variable `index` of `n`, at `value` (gradient = the index-th unit vector).
  static Dual variable(double value, int index) {
    Dual d(value);
    d.gradient_[index] = 1.0;
    return d;
  }

  double value() const { return value_; }
  const GradientType& gradient() const { return gradient_; }
  /// The Hessian (symmetric); only for `Dual<n, true>`.
  HessianType hessian() const
    requires kWithHessian
  {
    HessianType H;
    int k = 0;
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i) H(i, j) = H(j, i) = hessian_[k++];
    return H;
  }

  /// f(this) for a scalar function with f(v) = `f`, f'(v) = `d1`, f''(v) = `d2` (chain rule).
  Dual apply(double f, double d1, double d2) const {
    Dual r(NoInit{});
    r.value_ = f;
    r.gradient_.noalias() = d1 * gradient_;
    if constexpr (kWithHessian) {
      r.hessian_.noalias() = d1 * hessian_;
      add_symmetric_outer(r.hessian_, d2 * gradient_, gradient_);
    }
    return r;
  }

  Dual operator-() const { return apply(-value_, -1.0, 0.0); }
  Dual operator+() const { return *this; }

  Dual& operator+=(const Dual& b) {
    value_ += b.value_;
    gradient_ += b.gradient_;
    if constexpr (kWithHessian) hessian_ += b.hessian_;
    return *this;
  }
  Dual& operator-=(const Dual& b) {
    value_ -= b.value_;
    gradient_ -= b.gradient_;
    if constexpr (kWithHessian) hessian_ -= b.hessian_;
    return *this;
  }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }
  Dual& operator/=(const Dual& b) { return *this = *this / b; }
  Dual& operator+=(double b) {
    value_ += b;
    return *this;
  }
  Dual& operator-=(double b) {
    value_ -= b;
    return *this;
  }
  Dual& operator*=(double b) {
    value_ *= b;
    gradient_ *= b;
    if constexpr (kWithHessian) hessian_ *= b;
    return *this;
  }
  Dual& operator/=(double b) { return *this *= 1.0 / b; }

  friend Dual operator+(Dual a, const Dual& b) { return a += b; }
  friend Dual operator-(Dual a, const Dual& b) { return a -= b; }
  friend Dual operator+(Dual a, double b) { return a += b; }
  friend Dual operator+(double a, Dual b) { return b += a; }
  friend Dual operator-(Dual a, double b) { return a -= b; }
  friend Dual operator-(double a, const Dual& b) {
    Dual r = -b;
    r.value_ += a;
    return r;
  }
  friend Dual operator*(Dual a, double b) { return a *= b; }
  friend Dual operator*(double a, Dual b) { return b *= a; }
  friend Dual operator/(Dual a, double b) { return a *= 1.0 / b; }
  friend Dual operator/(double a, const Dual& b) {
    const double inv = 1.0 / b.value_;
    return b.apply(a * inv, -a * inv * inv, 2.0 * a * inv * inv * inv);
  }
  /// (ab)' = a'b + ab', (ab)'' = a''b + ab'' + a'b'ᵀ + b'a'ᵀ.
  friend Dual operator*(const Dual& a, const Dual& b) {
    Dual r(NoInit{});
    r.value_ = a.value_ * b.value_;
    r.gradient_.noalias() = a.value_ * b.gradient_;
    r.gradient_.noalias() += b.value_ * a.gradient_;
    if constexpr (kWithHessian) {
      r.hessian_.noalias() = a.value_ * b.hessian_;
      r.hessian_.noalias() += b.value_ * a.hessian_;
      add_symmetric_outer(r.hessian_, a.gradient_, b.gradient_);
      add_symmetric_outer(r.hessian_, b.gradient_, a.gradient_);
    }
    return r;
  }
  friend Dual operator/(const Dual& a, const Dual& b) { return a * (1.0 / b); }

  friend bool operator==(const Dual& a, const Dual& b) { return a.value_ == b.value_; }
  friend auto operator<=>(const Dual& a, const Dual& b) { return a.value_ <=> b.value_; }
  friend bool operator==(const Dual& a, double b) { return a.value_ == b; }
  friend auto operator<=>(const Dual& a, double b) { return a.value_ <=> b; }

 private:
  struct NoInit {};
  explicit Dual(NoInit) {}
  // The Hessian is symmetric: its lower triangle, packed column by column, is all that is
  // stored and updated (n(n+1)/2 entries instead of n²).
  static constexpr int kPacked = kWithHessian ? n * (n + 1) / 2 : 0;
  using PackedHessian = Eigen::Matrix<double, kPacked, 1>;

  /// H += lower triangle of u vᵀ (packed).
  static void add_symmetric_outer(PackedHessian& H, const GradientType& u, const GradientType& v) {
    int k = 0;
    for (int j = 0; j < n; ++j) {
      const int len = n - j;
      H.segment(k, len).noalias() += v[j] * u.tail(len);
      k += len;
    }
  }

  double value_;
  GradientType gradient_;
  PackedHessian hessian_;
};

template <class T>
inline constexpr bool kIsDual = false;
template <int n, bool h>
inline constexpr bool kIsDual<Dual<n, h>> = true;

/// The value of a `double` or a dual number (for branching and iterating on values).
inline double value_of(double x) { return x; }
template <int n, bool h>
double value_of(const Dual<n, h>& x) {
  return x.value();
}

/// The scalar type of an Eigen expression or a scalar.
template <class X>
using ScalarOf = typename std::decay_t<X>::Scalar;

/// The vector of `n` independent variables at `values` (for `T = double`, the values themselves).
template <class T, int n>
Eigen::Matrix<T, n, 1> make_variables(const Eigen::Matrix<double, n, 1>& values) {
  Eigen::Matrix<T, n, 1> x;
  for (int i = 0; i < n; ++i) {
    if constexpr (kIsDual<T>)
      x[i] = T::variable(values[i], i);
    else
      x[i] = values[i];
  }
  return x;
}

// ---- Elementary functions (found by argument-dependent lookup, also from inside Eigen) -------

template <int n, bool h>
Dual<n, h> sqrt(const Dual<n, h>& x) {
  const double s = std::sqrt(x.value());
  return x.apply(s, 0.5 / s, -0.25 / (s * x.value()));
}
template <int n, bool h>
Dual<n, h> cbrt(const Dual<n, h>& x) {
  const double c = std::cbrt(x.value());
  const double d1 = 1.0 / (3.0 * c * c);
  return x.apply(c, d1, -2.0 * d1 / (3.0 * x.value()));
}
template <int n, bool h>
Dual<n, h> exp(const Dual<n, h>& x) {
  const double e = std::exp(x.value());
  return x.apply(e, e, e);
}
template <int n, bool h>
Dual<n, h> log(const Dual<n, h>& x) {
  const double inv = 1.0 / x.value();
  return x.apply(std::log(x.value()), inv, -inv * inv);
}
template <int n, bool h>
Dual<n, h> log1p(const Dual<n, h>& x) {
  const double inv = 1.0 / (1.0 + x.value());
  return x.apply(std::log1p(x.value()), inv, -inv * inv);
}
template <int n, bool h>
Dual<n, h> pow(const Dual<n, h>& x, double p) {
  const double v = x.value();
  if (p == 0.0) return Dual<n, h>(1.0);
  if (p == 1.0) return x;
  if (p == 2.0) return x.apply(v * v, 2.0 * v, 2.0);
  const double vp2 = std::pow(v, p - 2.0);
  return x.apply(vp2 * v * v, p * vp2 * v, p * (p - 1.0) * vp2);
}
/// x^y = exp(y log x), for x > 0.
template <int n, bool h>
Dual<n, h> pow(const Dual<n, h>& x, const Dual<n, h>& y) {
  return exp(y * log(x));
}
template <int n, bool h>
Dual<n, h> pow(double x, const Dual<n, h>& y) {
  return exp(y * std::log(x));
}
template <int n, bool h>
Dual<n, h> square(const Dual<n, h>& x) {
  return x.apply(x.value() * x.value(), 2.0 * x.value(), 2.0);
}
template <int n, bool h>
Dual<n, h> abs(const Dual<n, h>& x) {
  return x.value() < 0.0 ? -x : x;
}
template <int n, bool h>
Dual<n, h> sin(const Dual<n, h>& x) {
  const double s = std::sin(x.value());
  return x.apply(s, std::cos(x.value()), -s);
}
template <int n, bool h>
Dual<n, h> cos(const Dual<n, h>& x) {
  const double c = std::cos(x.value());
  return x.apply(c, -std::sin(x.value()), -c);
}
template <int n, bool h>
Dual<n, h> tan(const Dual<n, h>& x) {
  const double t = std::tan(x.value());
  const double d1 = 1.0 + t * t;
  return x.apply(t, d1, 2.0 * t * d1);
}
template <int n, bool h>
Dual<n, h> asin(const Dual<n, h>& x) {
  const double v = x.value(), r = 1.0 / std::sqrt(1.0 - v * v);
  return x.apply(std::asin(v), r, v * r * r * r);
}
template <int n, bool h>
Dual<n, h> acos(const Dual<n, h>& x) {
  const double v = x.value(), r = 1.0 / std::sqrt(1.0 - v * v);
  return x.apply(std::acos(v), -r, -v * r * r * r);
}
template <int n, bool h>
Dual<n, h> atan(const Dual<n, h>& x) {
  const double v = x.value(), d1 = 1.0 / (1.0 + v * v);
  return x.apply(std::atan(v), d1, -2.0 * v * d1 * d1);
}
/// atan2(y, x) = the angle of (x, y); its derivatives are those of atan(y / x) wherever x ≠ 0,
/// written in a form that also holds at x = 0.
template <int n, bool h>
Dual<n, h> atan2(const Dual<n, h>& y, const Dual<n, h>& x) {
  const double angle = std::atan2(y.value(), x.value());
  // Differentiate the smooth expression atan(y/x) + const or −atan(x/y) + const, whichever
  // divides by the larger magnitude, and put the exact angle in the value.
  Dual<n, h> r = std::abs(x.value()) >= std::abs(y.value()) ? atan(y / x) : -atan(x / y);
  r += angle - r.value();
  return r;
}
template <int n, bool h>
Dual<n, h> sinh(const Dual<n, h>& x) {
  const double s = std::sinh(x.value());
  return x.apply(s, std::cosh(x.value()), s);
}
template <int n, bool h>
Dual<n, h> cosh(const Dual<n, h>& x) {
  const double c = std::cosh(x.value());
  return x.apply(c, std::sinh(x.value()), c);
}
template <int n, bool h>
Dual<n, h> tanh(const Dual<n, h>& x) {
  const double t = std::tanh(x.value()), d1 = 1.0 - t * t;
  return x.apply(t, d1, -2.0 * t * d1);
}
template <int n, bool h>
bool isfinite(const Dual<n, h>& x) {
  return std::isfinite(x.value());
}
template <int n, bool h>
bool isnan(const Dual<n, h>& x) {
  return std::isnan(x.value());
}
template <int n, bool h>
bool isinf(const Dual<n, h>& x) {
  return std::isinf(x.value());
}

}  // namespace dd_opt

namespace Eigen {
template <int n, bool h>
struct NumTraits<dd_opt::Dual<n, h>> : NumTraits<double> {
  using Real = dd_opt::Dual<n, h>;
  using NonInteger = dd_opt::Dual<n, h>;
  using Nested = dd_opt::Dual<n, h>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1 + n * (h ? n + 1 : 1),
    MulCost = 1 + 4 * n * (h ? n + 1 : 1),
  };
};
template <int n, bool h, typename BinaryOp>
struct ScalarBinaryOpTraits<dd_opt::Dual<n, h>, double, BinaryOp> {
  using ReturnType = dd_opt::Dual<n, h>;
};
template <int n, bool h, typename BinaryOp>
struct ScalarBinaryOpTraits<double, dd_opt::Dual<n, h>, BinaryOp> {
  using ReturnType = dd_opt::Dual<n, h>;
};
}  // namespace Eigen
