// Deform a planar triangle mesh with positional handles: the gecko of the AQP paper with its 60
// constraints, symmetric Dirichlet, no inverted triangle at any iterate.
//
//   example_deform_gecko [MESH.obj] [HANDLES.txt]   default: data/gecko.obj, data/gecko_constraints.txt
#include <dd_opt/deform/deform.hpp>
#include <dd_opt/mesh/obj.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  const char* mesh_path = argc > 1 ? argv[1] : "data/gecko.obj";
  const char* handles_path = argc > 2 ? argv[2] : "data/gecko_constraints.txt";
  try {
    using namespace dd_opt::deform;
    const dd_opt::mesh::SimplexMesh mesh = dd_opt::mesh::read_planar_obj(mesh_path);
    // One line per handle: `vertex x y` (0-based vertex, its target).
    const Handles handles = read_handles(handles_path, mesh.vertices.rows(), 2);

    DeformOptions options;  // symmetric Dirichlet, CN 1e-3
    options.method = "bcqn";
    const DeformResult r = deform(mesh.vertices, mesh.elements, handles, options);

    std::printf("%s: %s after %d iterations in %d increments, %.3f s\n", r.method.c_str(), r.termination.c_str(),
                r.iterations, r.increments, r.time_s);
    std::printf("energy per unit area %.6f (4: isometric), %lld inverted (most at any iterate: %lld)\n",
                r.energy_per_measure, static_cast<long long>(r.flipped), static_cast<long long>(r.max_flipped));
    return r.converged && r.max_flipped == 0 ? 0 : 1;
  } catch (const std::exception& e) {  // a bad handle file names its line
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
