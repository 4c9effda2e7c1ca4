// Writes example pictures to render_test::sample_dir() ($DD_OPT_RENDER_SAMPLES or
// <tmp>/dd_opt_render) for a person to look at, and checks the files read back.
#include "shapes.hpp"

#include <dd_opt/render/render.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace dd_opt::render;

namespace {

void save(const std::string& name, const Image& img) {
  const auto path = render_test::sample_dir() / name;
  write_png(path, img);
  MESSAGE("wrote ", path.string());
  CHECK(render_test::read_png(path) == img);
}

// Twist about the y axis growing with y, plus a bend: a stand-in for a deformation result.
Eigen::MatrixXd twisted(const Eigen::MatrixXd& V, double amount) {
  Eigen::MatrixXd W = V;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const double a = amount * V(i, 0);
    const double y = V(i, 1), z = V(i, 2);
    W(i, 1) = std::cos(a) * y - std::sin(a) * z + 0.3 * amount * V(i, 0) * V(i, 0);
    W(i, 2) = std::sin(a) * y + std::cos(a) * z;
  }
  return W;
}

}  // namespace

TEST_CASE("samples: pictures for a person to look at") {
  const auto cube = render_test::cube();
  save("cube.png", render_surface(cube.V, cube.F));
  RenderOptions wire;
  wire.wireframe = true;
  save("cube_wireframe.png", render_surface(cube.V, cube.F, wire));

  const auto tet = render_test::tetrahedron();
  save("tetrahedron.png", render_surface(tet.V, tet.F));

  // Torus coloured by 6 "subdomains" (angular sectors), smooth shading.
  const auto torus = render_test::torus(96, 48);
  Eigen::VectorXi labels(torus.F.rows());
  for (Eigen::Index f = 0; f < torus.F.rows(); ++f) {
    const Eigen::RowVector3d c = (torus.V.row(torus.F(f, 0)) + torus.V.row(torus.F(f, 1)) + torus.V.row(torus.F(f, 2))) / 3;
    labels[f] = static_cast<int>(std::floor((std::atan2(c.z(), c.x()) + std::numbers::pi) / (std::numbers::pi / 3))) % 6;
  }
  RenderOptions sub;
  sub.shading = Shading::gouraud;
  sub.face_colors = label_colors(labels);
  save("torus_subdomains.png", render_surface(torus.V, torus.F, sub));

  const auto sphere = render_test::sphere(64, 32);
  RenderOptions smooth;
  smooth.shading = Shading::gouraud;
  save("sphere_checkerboard.png", render_checkerboard_surface(sphere.V, sphere.F, sphere.UV, smooth));
  save("torus_checkerboard.png", render_checkerboard_surface(torus.V, torus.F, torus.UV, smooth));
  const auto coarse = render_test::torus(32, 12);
  save("torus_uv_layout.png", render_planar_mesh(coarse.UV, coarse.F));

  // A planar grid pushed around until some triangles flip; flipped ones in red.
  auto grid = render_test::grid(16, 12, 4.0 / 3.0, 1.0);
  Eigen::MatrixXd G = grid.V;
  for (Eigen::Index i = 0; i < G.rows(); ++i) {
    const double dx = G(i, 0) - 0.6, dy = G(i, 1) - 0.5, r2 = dx * dx + dy * dy;
    const double a = 3.0 * std::exp(-r2 / 0.02);
    G(i, 0) = 0.6 + std::cos(a) * dx - std::sin(a) * dy;
    G(i, 1) = 0.5 + std::sin(a) * dx + std::cos(a) * dy;
  }
  Planar2DOptions po;
  po.face_colors = flipped_face_colors(G, grid.F);
  save("planar_flipped.png", render_planar_mesh(G, grid.F, po));

  // Rest | deformed under one camera.
  const auto box = padded(bounding_box_3d(twisted(torus.V, 1.0)).extend(bounding_box_3d(torus.V)), 0.05);
  RenderOptions fixed;
  fixed.shading = Shading::gouraud;
  fixed.frame_box = box;
  fixed.width = 500;
  fixed.height = 400;
  save("rest_deformed.png",
       side_by_side(render_surface(torus.V, torus.F, fixed), render_surface(twisted(torus.V, 1.0), torus.F, fixed), 4,
                    {80, 80, 80}));

  // A short animation of the twist.
  const auto gif_path = render_test::sample_dir() / "torus_twist.gif";
  GifWriter gif(gif_path, fixed.width, fixed.height, 8);
  for (int k = 0; k <= 12; ++k) gif.add_frame(render_surface(twisted(torus.V, k / 12.0), torus.F, fixed));
  gif.finish();
  MESSAGE("wrote ", gif_path.string());
  CHECK(std::filesystem::file_size(gif_path) > 1000);
}
