// Twist a tet bar half a turn: its two end slabs are handles rotated by ∓90° about the bar's
// axis, symmetric Dirichlet, no inverted tet at any iterate.
//
//   example_twist_bar [DEGREES]      default: 180
#include <dd_opt/deform/deform.hpp>
#include <dd_opt/deform/handles.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>

int main(int argc, char** argv) {
  const double degrees = argc > 1 ? std::atof(argv[1]) : 180.0;
  try {
    using namespace dd_opt::deform;
    Eigen::MatrixXd V;
    Eigen::MatrixXi T;
    box_tet_mesh(20, 5, 5, 0.2, V, T);  // 4 × 1 × 1, 3,000 tets
    // The slabs of 2 % of the length at either end, rotated by −degrees/2 and +degrees/2 about x.
    const Handles handles = handles_from_rules(V, script_rules("twist", degrees, 0.02, 3, V));

    DeformOptions options;  // symmetric Dirichlet, CN 1e-3
    options.method = "pn";
    const DeformResult r = deform(V, T, handles, options);

    std::printf("%zu handles; %s: %s after %d iterations in %d increments, %.3f s\n", handles.vertices.size(),
                r.method.c_str(), r.termination.c_str(), r.iterations, r.increments, r.time_s);
    std::printf("energy per unit volume %.6f (6: isometric), %lld inverted (most at any iterate: %lld)\n",
                r.energy_per_measure, static_cast<long long>(r.flipped), static_cast<long long>(r.max_flipped));
    return r.converged && r.max_flipped == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
