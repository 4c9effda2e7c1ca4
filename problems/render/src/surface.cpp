#include <dd_opt/render/surface.hpp>

#include "raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace dd_opt::render {

namespace {

struct Camera {
  Eigen::Vector3d f, r, u;  // forward (view direction), right, up; orthonormal, right-handed screen
};

Camera make_camera(const RenderOptions& o, const char* who) {
  Eigen::Vector3d f;
  if (o.view_dir) {
    f = *o.view_dir;
    if (!f.allFinite() || f.norm() == 0.0)
      throw std::invalid_argument(std::string(who) + ": view_dir must be finite and non-zero");
    f.normalize();
  } else {
    const double az = o.azimuth_deg * std::numbers::pi / 180.0, el = o.elevation_deg * std::numbers::pi / 180.0;
    if (!std::isfinite(az) || !std::isfinite(el))
      throw std::invalid_argument(std::string(who) + ": azimuth / elevation must be finite");
    f = -Eigen::Vector3d(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  }
  Eigen::Vector3d up = o.up.allFinite() ? o.up : Eigen::Vector3d::UnitY();
  Eigen::Vector3d r = f.cross(up);
  if (r.norm() < 1e-9 * std::max(1.0, up.norm())) {  // up parallel to the view: any perpendicular will do
    up = std::abs(f.y()) < 0.9 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    r = f.cross(up);
  }
  r.normalize();
  return {f, r, r.cross(f)};
}

bool valid_face(const Eigen::MatrixXi& F, Eigen::Index f, Eigen::Index n) {
  for (int k = 0; k < 3; ++k)
    if (F(f, k) < 0 || F(f, k) >= n) return false;
  return true;
}

// Shared body of render_surface and render_checkerboard_surface (UV / checker null for the former).
Image render_3d(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd* UV,
                const Checkerboard* checker, const RenderOptions& o, const char* who) {
  detail::check_image_options(who, o.width, o.height, o.supersample, o.margin);
  if (V.cols() != 3 && !(V.rows() == 0))
    throw std::invalid_argument(std::string(who) + ": V must be n x 3, got " + std::to_string(V.cols()) + " columns");
  if (F.cols() != 3 && !(F.rows() == 0))
    throw std::invalid_argument(std::string(who) + ": F must be m x 3, got " + std::to_string(F.cols()) + " columns");
  const bool use_face_colors = !UV && !o.face_colors.empty();
  if (use_face_colors && o.face_colors.size() != std::size_t(F.rows()))
    throw std::invalid_argument(std::string(who) + ": face_colors has " + std::to_string(o.face_colors.size()) +
                                " entries for " + std::to_string(F.rows()) + " faces");
  if (UV && (UV->rows() != V.rows() || (UV->cols() != 2 && V.rows() > 0)))
    throw std::invalid_argument(std::string(who) + ": UV must be " + std::to_string(V.rows()) + " x 2");
  if (checker && checker->squares < 1)
    throw std::invalid_argument(std::string(who) + ": checkerboard squares must be >= 1");

  const int ss = o.supersample;
  const int sw = o.width * ss, sh = o.height * ss;  // the sample grid
  const Camera cam = make_camera(o, who);
  Eigen::Vector3d light = o.light_dir ? *o.light_dir : Eigen::Vector3d(-cam.f);
  if (!light.allFinite() || light.norm() == 0.0)
    throw std::invalid_argument(std::string(who) + ": light_dir must be finite and non-zero");
  light.normalize();

  const Eigen::Index n = V.rows(), m = F.rows();
  auto finite_uv = [&](Eigen::Index i) { return !UV || (std::isfinite((*UV)(i, 0)) && std::isfinite((*UV)(i, 1))); };
  auto drawable = [&](Eigen::Index f) {
    if (!valid_face(F, f, n)) return false;
    for (int k = 0; k < 3; ++k)
      if (!V.row(F(f, k)).allFinite() || !finite_uv(F(f, k))) return false;
    return true;
  };

  // Framing: the projection of the fixed box's corners, or of the vertices of drawable faces.
  std::vector<char> used(std::size_t(n), 0);
  for (Eigen::Index f = 0; f < m; ++f)
    if (drawable(f))
      for (int k = 0; k < 3; ++k) used[std::size_t(F(f, k))] = 1;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  auto extend = [&](const Eigen::Vector3d& p) {
    const double x = p.dot(cam.r), y = p.dot(cam.u);
    xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  };
  if (o.frame_box && !o.frame_box->isEmpty() && o.frame_box->min().allFinite() && o.frame_box->max().allFinite()) {
    for (int c = 0; c < 8; ++c) extend(o.frame_box->corner(static_cast<Eigen::AlignedBox3d::CornerType>(c)));
  } else {
    for (Eigen::Index i = 0; i < n; ++i)
      if (used[std::size_t(i)]) extend(V.row(i).transpose());
  }
  const detail::Fit fit = detail::fit_box(xmin, xmax, ymin, ymax, sw, sh, o.margin);

  std::vector<Eigen::Vector3d> P(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!used[std::size_t(i)]) continue;
    const Eigen::Vector3d p = V.row(i).transpose();
    P[std::size_t(i)] = Eigen::Vector3d(0.5 * sw + fit.scale * (p.dot(cam.r) - fit.cx),
                                        0.5 * sh - fit.scale * (p.dot(cam.u) - fit.cy), p.dot(cam.f));
  }

  // Triangle setups with their viewer-facing unit normals.
  std::vector<detail::Tri> tris;
  std::vector<Eigen::Vector3d> normals;  // unit, oriented towards the viewer
  std::vector<char> flipped;             // the face's own orientation points away from the viewer
  tris.reserve(std::size_t(m));
  normals.reserve(std::size_t(m));
  flipped.reserve(std::size_t(m));
  std::vector<Eigen::Vector3d> vertex_normals;
  if (o.shading == Shading::gouraud) vertex_normals.assign(std::size_t(n), Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < m; ++f) {
    if (!drawable(f)) continue;
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const Eigen::Vector3d pa = V.row(a).transpose(), pb = V.row(b).transpose(), pc = V.row(c).transpose();
    Eigen::Vector3d nrm = (pb - pa).cross(pc - pa);
    if (!nrm.allFinite()) continue;
    if (!vertex_normals.empty())
      for (int k = 0; k < 3; ++k) vertex_normals[std::size_t(F(f, k))] += nrm;  // area weighted
    const double len = nrm.norm();
    detail::Tri t;
    if (len == 0.0 || !detail::setup_triangle(P[std::size_t(a)], P[std::size_t(b)], P[std::size_t(c)], t)) continue;
    t.face = static_cast<int>(f);
    t.v[0] = a, t.v[1] = b, t.v[2] = c;
    nrm /= len;
    const bool away = nrm.dot(cam.f) > 0;
    tris.push_back(t);
    normals.push_back(away ? Eigen::Vector3d(-nrm) : nrm);
    flipped.push_back(away ? 1 : 0);
  }
  for (auto& vn : vertex_normals) {
    const double len = vn.norm();
    vn = len > 0 ? Eigen::Vector3d(vn / len) : Eigen::Vector3d::Zero();
  }


  // Checkerboard cell size and origin.
  double u0 = 0, v0 = 0, cell = 1;
  if (checker) {
    Eigen::AlignedBox2d box;
    if (checker->uv_box && !checker->uv_box->isEmpty()) {
      box = *checker->uv_box;
    } else {
      for (Eigen::Index i = 0; i < n; ++i)
        if (used[std::size_t(i)]) box.extend(UV->row(i).transpose().eval());
    }
    if (!box.isEmpty()) {
      u0 = box.min().x(), v0 = box.min().y();
      const double side = std::max(box.sizes().x(), box.sizes().y());
      if (side > 0 && std::isfinite(side)) cell = side / checker->squares;
    }
  }

  // Shade every sample from the triangle that won it, box-filtering straight into the image.
  const float bg[3] = {detail::channel(o.background.r), detail::channel(o.background.g), detail::channel(o.background.b)};
  const float wire[3] = {detail::channel(o.wire_color.r), detail::channel(o.wire_color.g), detail::channel(o.wire_color.b)};
  const double half_wire = 0.5 * o.wire_width * ss;
  auto shade = [&](const detail::Band& band, int x, int y, float out[3]) {
    const std::int32_t id = band.id[band.index(x, y)];
    if (id < 0) {
      out[0] = bg[0], out[1] = bg[1], out[2] = bg[2];
      return;
    }
    const detail::Tri& t = tris[std::size_t(id)];
    double l[3];
    t.lambdas(x + 0.5, y + 0.5, l);
    for (double& li : l) li = std::clamp(li, 0.0, 1.0);

    Rgb base = use_face_colors ? o.face_colors[std::size_t(t.face)] : o.base_color;
    if (checker) {
      double uv[2];
      for (int c = 0; c < 2; ++c) uv[c] = l[0] * (*UV)(t.v[0], c) + l[1] * (*UV)(t.v[1], c) + l[2] * (*UV)(t.v[2], c);
      const long long i = static_cast<long long>(std::floor((uv[0] - u0) / cell));
      const long long j = static_cast<long long>(std::floor((uv[1] - v0) / cell));
      base = ((i + j) & 1) ? checker->color_b : checker->color_a;
    }

    Eigen::Vector3d nrm = normals[std::size_t(id)];
    if (o.shading == Shading::gouraud) {
      const Eigen::Vector3d vn = l[0] * vertex_normals[std::size_t(t.v[0])] +
                                 l[1] * vertex_normals[std::size_t(t.v[1])] + l[2] * vertex_normals[std::size_t(t.v[2])];
      const double len = vn.norm();
      if (len > 1e-12) nrm = (flipped[std::size_t(id)] ? -vn : vn) / len;
    }
    const float I = static_cast<float>(o.ambient + o.diffuse * std::max(0.0, nrm.dot(light)));
    out[0] = std::min(255.0f, I * detail::channel(base.r));
    out[1] = std::min(255.0f, I * detail::channel(base.g));
    out[2] = std::min(255.0f, I * detail::channel(base.b));

    if (o.wireframe) {
      const double d = std::min({l[0] * t.height[0], l[1] * t.height[1], l[2] * t.height[2]});
      const float a = static_cast<float>(std::clamp(half_wire + 0.5 - d, 0.0, 1.0));
      for (int c = 0; c < 3; ++c) out[c] += a * (wire[c] - out[c]);
    }
  };

  Image img(o.width, o.height);
  const float norm = 1.0f / float(ss * ss);
  const detail::Bins bins(sh, detail::band_rows_for(ss), tris.size(), [&](std::size_t k) {
    return std::pair{tris[k].miny, tris[k].maxy};
  });
  detail::render_bands(sw, sh, bins, tris, true, false, [&](const detail::Band& band, int) {
    for (int Y = band.y0 / ss; Y < band.y1 / ss; ++Y) {
      std::uint8_t* row = img.data() + 3 * std::size_t(Y) * std::size_t(o.width);
      for (int X = 0; X < o.width; ++X) {
        float acc[3] = {0, 0, 0}, c[3];
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i) {
            shade(band, X * ss + i, Y * ss + j, c);
            acc[0] += c[0], acc[1] += c[1], acc[2] += c[2];
          }
        for (int ch = 0; ch < 3; ++ch)
          row[3 * X + ch] = static_cast<std::uint8_t>(std::clamp(acc[ch] * norm + 0.5f, 0.0f, 255.0f));
      }
    }
  });
  return img;
}

}  // namespace

Image render_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const RenderOptions& options) {
  return render_3d(V, F, nullptr, nullptr, options, "dd_opt::render::render_surface");
}

Image render_checkerboard_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                  const RenderOptions& options, const Checkerboard& checker) {
  return render_3d(V, F, &UV, &checker, options, "dd_opt::render::render_checkerboard_surface");
}

Eigen::AlignedBox3d bounding_box_3d(const Eigen::MatrixXd& V) {
  Eigen::AlignedBox3d box;
  if (V.cols() != 3) throw std::invalid_argument("dd_opt::render::bounding_box_3d: V must be n x 3");
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    if (V.row(i).allFinite()) box.extend(V.row(i).transpose().eval());
  return box;
}

Eigen::AlignedBox2d bounding_box_2d(const Eigen::MatrixXd& V) {
  Eigen::AlignedBox2d box;
  if (V.cols() < 2) throw std::invalid_argument("dd_opt::render::bounding_box_2d: V needs 2 columns");
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector2d p(V(i, 0), V(i, 1));
    if (p.allFinite()) box.extend(p);
  }
  return box;
}

}  // namespace dd_opt::render
