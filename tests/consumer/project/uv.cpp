// Uses the installed dd_opt::mesh and dd_opt::uv: reads a disk-topology OBJ (the argument; the test
// passes the repository's data/cat_f1500.obj), parameterizes it with symmetric Dirichlet and DOT,
// and checks that the solve converged and that no triangle of the result, or of any iterate, is
// flipped.
#include <dd_opt/mesh/mesh.hpp>
#include <dd_opt/mesh/obj.hpp>
#include <dd_opt/uv/parameterize.hpp>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: dd_opt_consumer_uv DISK.obj\n");
    return 2;
  }
  const dd_opt::mesh::SurfaceMesh disk = dd_opt::mesh::read_obj_surface(argv[1]);

  dd_opt::uv::UvOptions options;
  options.method = "dot";
  options.subdomains = 2;
  const dd_opt::uv::UvResult r = dd_opt::uv::parameterize(disk, options, argv[1]);
  const bool ok = r.summary.converged() && r.flipped == 0 && r.max_flipped_iterate == 0 &&
                  r.uv.rows() == disk.vertices.rows() && r.energy_normalized >= 4.0 - 1e-9;
  std::printf("dd_opt consumer (uv): %s, %d iterations, normalized energy %.6f, %lld flipped: %s\n",
              std::string(dd_opt::to_string(r.summary.termination)).c_str(), r.summary.iterations,
              r.energy_normalized, static_cast<long long>(r.flipped), ok ? "ok" : "WRONG");
  return ok ? 0 : 1;
}
