// Micro-benchmark of the isotropic hot path (not a test): ns per element of
// SimplexEnergy<FixedCorotational, 3>::eval for value, value + gradient and
// value + gradient + projected Hessian, on random deformation gradients near rotations, plus the
// signed SVD on its own and Eigen's JacobiSVD for scale; then the same FCR written once for
// automatic differentiation (dd_opt::isotropic::make_auto_simplex_energy), over the 9 entries of
// F and over the 12 vertex DOFs, with and without the PSD projection, and the FCR density
// differentiated by Eigen's AutoDiffScalar (plain for gradients, nested for Hessians) to compare
// dual-number types.
//
// Usage: bench_isotropic [num_elements = 100000] [repetitions = 7]
// Single-threaded; reports the minimum over repetitions of the per-thread CPU time (robust to
// other load on the machine) and the matching wall time.

#include "dd_opt/isotropic/auto_simplex_energy.hpp"
#include "dd_opt/isotropic/isotropic.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <unsupported/Eigen/AutoDiff>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <random>
#include <vector>

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

volatile double g_sink = 0.0;

// The fixed-corotational density μ Σ(σᵢ − 1)² + λ/2 (J − 1)², written once for every scalar type.
struct AutoFcr {
  double mu, lambda;
  template <class M>
  auto operator()(const M& F) const {
    const auto J = F.determinant();
    return mu * (F.squaredNorm() - 2.0 * dd_opt::isotropic::signed_singular_value_sum(F) + 3.0) +
           0.5 * lambda * (J - 1.0) * (J - 1.0);
  }
};

/// Runs `body()` (one pass over all elements) `reps` times; prints min CPU and wall ns/element.
template <class Body>
void measure(const char* name, int num, int reps, Body body) {
  double best_cpu = std::numeric_limits<double>::infinity(), best_wall = best_cpu;
  for (int r = 0; r < reps; ++r) {
    const double c0 = thread_cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    g_sink = g_sink + body();
    const auto w1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_seconds();
    best_cpu = std::min(best_cpu, (c1 - c0) * 1e9 / num);
    best_wall = std::min(best_wall, std::chrono::duration<double, std::nano>(w1 - w0).count() / num);
  }
  std::printf("  %-44s %9.1f ns/element (cpu)  %9.1f (wall)\n", name, best_cpu, best_wall);
}

}  // namespace

// value_of for Eigen's AutoDiffScalar (found by argument-dependent lookup), so that the same
// density runs on it.
namespace Eigen {
template <class D>
double value_of(const AutoDiffScalar<D>& x) {
  using dd_opt::value_of;
  return value_of(x.value());
}
}  // namespace Eigen

int main(int argc, char** argv) {
  using namespace dd_opt::isotropic;
  const int num = argc > 1 ? std::max(1, std::atoi(argv[1])) : 100000;
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 7;
  using Energy = SimplexEnergy<FixedCorotational, 3>;

  // Random well-shaped rest tets, each deformed by F = R (I + 0.05 E) (near a rotation).
  std::mt19937_64 gen(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::array<dd_opt::Index, 4>> simplices(num);
  std::vector<Mat<3>> Dm(num);
  std::vector<double> weights(num);
  std::vector<Energy::ElementVector> x(num);
  std::vector<Mat<3>> F(num);
  for (int e = 0; e < num; ++e) {
    Mat<3> D;
    for (int i = 0; i < 9; ++i) D(i) = 0.3 * u(gen);
    D += Mat<3>::Identity();
    if (D.determinant() < 0.0) D.col(0) *= -1.0;
    Dm[e] = D;
    weights[e] = D.determinant() / 6.0;
    for (int a = 0; a < 4; ++a) simplices[e][a] = 4 * e + a;
    Eigen::Quaterniond q(u(gen), u(gen), u(gen), u(gen));
    q.normalize();
    Mat<3> E;
    for (int i = 0; i < 9; ++i) E(i) = 0.05 * u(gen);
    F[e] = q.toRotationMatrix() * (Mat<3>::Identity() + E);
    const Mat<3> Ds = F[e] * D;
    x[e].head<3>() = Eigen::Vector3d(u(gen), u(gen), u(gen));
    for (int k = 0; k < 3; ++k) x[e].segment<3>(3 * (k + 1)) = x[e].head<3>() + Ds.col(k);
  }
  const LameParameters lame = lame_from_young_poisson(1e5, 0.4);
  const Energy energy(simplices, Dm, weights, FixedCorotational{lame.mu, lame.lambda});

  std::printf("bench_isotropic: FixedCorotational, 3D, %d tets near rotations, min of %d runs, 1 thread\n", num, reps);
  Energy::ElementVector g;
  Energy::ElementMatrix H;
  measure("SimplexEnergy::eval value", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += energy.eval(e, x[e], nullptr, nullptr);
    return s;
  });
  measure("SimplexEnergy::eval value + gradient", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += energy.eval(e, x[e], &g, nullptr) + g[0];
    return s;
  });
  measure("SimplexEnergy::eval value + gradient + Hessian", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += energy.eval(e, x[e], &g, &H) + g[0] + H(3, 5);
    return s;
  });
  measure("signed_singular_values (3x3)", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += signed_singular_values(F[e]).sum();
    return s;
  });
  measure("signed_svd (3x3)", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      const SignedSvd<3> r = signed_svd(F[e]);
      s += r.sigma[2] + r.U(0, 1) + r.V(2, 0);
    }
    return s;
  });
  measure("Eigen::JacobiSVD (3x3, U and V), for scale", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      Eigen::JacobiSVD<Mat<3>> svd(F[e], Eigen::ComputeFullU | Eigen::ComputeFullV);
      s += svd.singularValues()[2] + svd.matrixU()(0, 1);
    }
    return s;
  });
  measure("density_derivatives P + projected dP/dF (9x9)", num, reps, [&] {
    double s = 0.0;
    Mat<3> P;
    Eigen::Matrix<double, 9, 9> C;
    const FixedCorotational model{lame.mu, lame.lambda};
    for (int e = 0; e < num; ++e) s += density_derivatives(model, F[e], &P, &C) + C(2, 7);
    return s;
  });

  // The same energy from AutoFcr: rest vertices 0, D's columns per tet.
  Eigen::MatrixXd rest(4 * num, 3);
  Eigen::MatrixXi tets(num, 4);
  for (int e = 0; e < num; ++e) {
    rest.row(4 * e).setZero();
    for (int k = 0; k < 3; ++k) rest.row(4 * e + k + 1) = Dm[e].col(k).transpose();
    for (int a = 0; a < 4; ++a) tets(e, a) = 4 * e + a;
  }
  const AutoFcr fcr{lame.mu, lame.lambda};
  const auto automatic = make_auto_simplex_energy<3>(rest, tets, fcr);
  dd_opt::AutoEnergyOptions exact;
  exact.project_hessian = false;
  const auto automatic_exact = make_auto_simplex_energy<3>(rest, tets, fcr, exact);
  measure("automatic FCR (9 F variables) value", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += automatic.eval(e, x[e], nullptr, nullptr);
    return s;
  });
  measure("automatic FCR value + gradient", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += automatic.eval(e, x[e], &g, nullptr) + g[0];
    return s;
  });
  measure("automatic FCR value + gradient + Hessian", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += automatic.eval(e, x[e], &g, &H) + g[0] + H(3, 5);
    return s;
  });
  measure("automatic FCR ... + exact Hessian (no projection)", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += automatic_exact.eval(e, x[e], &g, &H) + g[0] + H(3, 5);
    return s;
  });
  // Over the 12 vertex DOFs: the value function forms F itself.
  std::vector<Mat<3>> Dm_inverse(num);
  for (int e = 0; e < num; ++e) Dm_inverse[e] = Dm[e].inverse();
  auto over_dofs = [&](const auto& xl, dd_opt::Index e) {
    using T = dd_opt::ScalarOf<decltype(xl)>;
    Eigen::Matrix<T, 3, 3> Ds;
    for (int k = 0; k < 3; ++k) Ds.col(k) = xl.template segment<3>(3 * k + 3) - xl.template head<3>();
    return weights[e] * fcr(Eigen::Matrix<T, 3, 3>(Ds * Dm_inverse[e]));
  };
  const auto automatic_dofs = dd_opt::make_auto_energy<4, 3>(simplices, over_dofs);
  measure("automatic FCR (12 DOF variables) value + gradient", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += automatic_dofs.eval(e, x[e], &g, nullptr) + g[0];
    return s;
  });
  measure("automatic FCR (12 DOF variables) ... + Hessian", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) s += automatic_dofs.eval(e, x[e], &g, &H) + g[0] + H(3, 5);
    return s;
  });
  // The density alone (no chain rule, no projection) with Eigen's AutoDiffScalar and dd_opt::Dual.
  using Gradient9 = Eigen::Matrix<double, 9, 1>;
  using Eigen1 = Eigen::AutoDiffScalar<Gradient9>;
  using Eigen2 = Eigen::AutoDiffScalar<Eigen::Matrix<Eigen1, 9, 1>>;
  measure("FCR density gradient, Eigen AutoDiffScalar", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      Eigen::Matrix<Eigen1, 3, 3> Fa;
      for (int i = 0; i < 9; ++i) Fa(i) = Eigen1(F[e](i), 9, i);
      s += fcr(Fa).derivatives()[4];
    }
    return s;
  });
  measure("FCR density gradient, dd_opt::Dual<9, false>", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      const auto u = dd_opt::make_variables<dd_opt::Dual<9, false>, 9>(Gradient9(Eigen::Map<const Gradient9>(F[e].data())));
      s += fcr(Eigen::Map<const Eigen::Matrix<dd_opt::Dual<9, false>, 3, 3>>(u.data()).eval()).gradient()[4];
    }
    return s;
  });
  measure("FCR density Hessian, nested Eigen AutoDiffScalar", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      Eigen::Matrix<Eigen2, 3, 3> Fa;
      for (int i = 0; i < 9; ++i) {
        Fa(i).value() = Eigen1(F[e](i), 9, i);
        Fa(i).derivatives().resize(9);
        for (int j = 0; j < 9; ++j) Fa(i).derivatives()[j] = Eigen1(i == j ? 1.0 : 0.0, Gradient9::Zero());
      }
      s += fcr(Fa).derivatives()[4].derivatives()[2];
    }
    return s;
  });
  measure("FCR density Hessian, dd_opt::Dual<9, true>", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      const auto u = dd_opt::make_variables<dd_opt::Dual<9, true>, 9>(Gradient9(Eigen::Map<const Gradient9>(F[e].data())));
      s += fcr(Eigen::Map<const Eigen::Matrix<dd_opt::Dual<9, true>, 3, 3>>(u.data()).eval()).hessian()(4, 2);
    }
    return s;
  });
  measure("FCR density Hessian, Dual<9, true>, + project_psd", num, reps, [&] {
    double s = 0.0;
    for (int e = 0; e < num; ++e) {
      const auto u = dd_opt::make_variables<dd_opt::Dual<9, true>, 9>(Gradient9(Eigen::Map<const Gradient9>(F[e].data())));
      Eigen::Matrix<double, 9, 9> M = fcr(Eigen::Map<const Eigen::Matrix<dd_opt::Dual<9, true>, 3, 3>>(u.data()).eval()).hessian();
      dd_opt::project_psd(M);
      s += M(4, 2);
    }
    return s;
  });
  return 0;
}
