// bench_render [segments [threads]]: times render_surface (flat, Gouraud, wireframe),
// render_checkerboard_surface and render_planar_mesh on a torus of 2 * segments^2 triangles
// (default 100: 20K triangles) at 800x600, 2x supersampling; wall and process CPU milliseconds,
// best of 7. threads (default: all) caps the TBB worker count.
#include <dd_opt/render/render.hpp>

#include <tbb/global_control.h>

#include <chrono>
#include <ctime>
#include <memory>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace {

void torus(int nu, Eigen::MatrixXd& V, Eigen::MatrixXi& F, Eigen::MatrixXd& UV) {
  const int nv = nu;
  V.resize(nu * nv, 3);
  UV.resize(nu * nv, 2);
  F.resize(2 * nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * std::numbers::pi * i / nu, b = 2 * std::numbers::pi * j / nv;
      V.row(i * nv + j) << (1 + 0.4 * std::cos(b)) * std::cos(a), 0.4 * std::sin(b), (1 + 0.4 * std::cos(b)) * std::sin(a);
      UV.row(i * nv + j) << double(i) / nu, double(j) / nv;
      const int p = i * nv + j, q = ((i + 1) % nu) * nv + j, r = ((i + 1) % nu) * nv + (j + 1) % nv,
                t = i * nv + (j + 1) % nv;
      F.row(2 * p) << p, q, r;
      F.row(2 * p + 1) << p, r, t;
    }
}

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * double(ts.tv_sec) + 1e-6 * double(ts.tv_nsec);
}

struct Timing {
  double wall, cpu;
};

template <class Fn>
Timing best_ms(Fn&& fn, int reps = 7) {
  Timing best{1e30, 1e30};
  for (int k = 0; k < reps; ++k) {
    const double c0 = cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    best.wall = std::min(best.wall, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    best.cpu = std::min(best.cpu, cpu_ms() - c0);
  }
  return best;
}

void report(const char* what, Timing t) { std::printf("%-26s %8.2f ms wall %8.2f ms cpu\n", what, t.wall, t.cpu); }

}  // namespace

int main(int argc, char** argv) {
  using namespace dd_opt::render;
  const int seg = argc > 1 ? std::atoi(argv[1]) : 100;
  std::unique_ptr<tbb::global_control> limit;
  if (argc > 2)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::atoi(argv[2]));
  Eigen::MatrixXd V, UV;
  Eigen::MatrixXi F;
  torus(seg, V, F, UV);
  RenderOptions flat;
  RenderOptions smooth;
  smooth.shading = Shading::gouraud;
  RenderOptions wire;
  wire.wireframe = true;
  volatile int sink = 0;
  std::printf("%lld triangles, 800x600, supersample 2 (best of 7)\n", static_cast<long long>(F.rows()));
  report("render_surface flat", best_ms([&] { sink = sink + render_surface(V, F, flat).width(); }));
  report("render_surface gouraud", best_ms([&] { sink = sink + render_surface(V, F, smooth).width(); }));
  report("render_surface wireframe", best_ms([&] { sink = sink + render_surface(V, F, wire).width(); }));
  report("checkerboard surface", best_ms([&] { sink = sink + render_checkerboard_surface(V, F, UV, smooth).width(); }));
  report("render_planar_mesh (UV)", best_ms([&] { sink = sink + render_planar_mesh(UV, F).width(); }));
  const Image img = render_surface(V, F, smooth);
  report("write_png", best_ms([&] { write_png("bench_render.png", img); }, 3));
  return 0;
}
