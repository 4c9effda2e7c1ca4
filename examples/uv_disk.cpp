// UV-parameterize a disk-topology surface with DOT (symmetric Dirichlet, no flipped triangle at
// any iterate) and write it as an OBJ with one texture coordinate per vertex.
//
//   example_uv_disk [MESH.obj|.off] [OUT.obj]      default: data/cat_f1500.obj, cat_uv.obj
#include <dd_opt/mesh/obj.hpp>
#include <dd_opt/uv/parameterize.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  const char* in = argc > 1 ? argv[1] : "data/cat_f1500.obj";
  const char* out = argc > 2 ? argv[2] : "cat_uv.obj";
  try {
    const dd_opt::mesh::SurfaceMesh surface = dd_opt::mesh::read_surface(in);

    dd_opt::uv::UvOptions options;  // symmetric Dirichlet from the cotan harmonic map, CN 1e-3
    options.method = "dot";         // or "pn", "bcqn", "slim", ... (dd_opt::uv::method_names())
    const dd_opt::uv::UvResult r = dd_opt::uv::parameterize(surface, options, in);

    dd_opt::mesh::write_obj(out, surface.vertices, surface.faces, r.uv);
    std::printf("%s\n", r.summary.brief_report().c_str());
    std::printf("energy/area %.6f (4: isometric), %lld flipped faces, wrote %s\n", r.energy_normalized,
                static_cast<long long>(r.flipped), out);
    return r.summary.converged() && r.flipped == 0 ? 0 : 1;
  } catch (const std::exception& e) {  // unreadable mesh, not a disk, bad options: named in the message
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
