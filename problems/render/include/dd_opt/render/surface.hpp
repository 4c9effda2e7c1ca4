#pragma once
/// @file
/// Shaded pictures of triangle surfaces in 3D.
///
/// Camera: orthographic, fixed by the options alone (never by the previous frame). By default it
/// looks at the surface from azimuth 30 deg (about +y, from +z towards +x) and elevation 20 deg
/// (towards +y), with y up, and the projection of the surface (or of `frame_box`) is fitted into
/// the image with a `margin` fraction left free on each side. Pass the same `frame_box` for every
/// frame of an animation (e.g. `padded(bounding_box_3d(V_rest), 0.2)`) to keep the camera fixed.
///
/// Shading: Lambert + ambient, the light coming from the camera unless `light_dir` says otherwise.
/// Faces are two-sided: a back face is lit as if its normal pointed towards the viewer.
/// Visibility is z-buffered; `supersample` x `supersample` samples per pixel are box-filtered.
///
/// Robustness: triangles with an index out of range, a non-finite vertex, or zero projected area
/// (degenerate or seen edge-on) are skipped; an input with nothing drawable gives the background.

#include <dd_opt/render/image.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace dd_opt::render {

enum class Shading {
  flat,     ///< one normal per face
  gouraud,  ///< area-weighted per-vertex normals, interpolated across each face
};

struct RenderOptions {
  int width = 800;
  int height = 600;
  /// View from these angles when `view_dir` is unset: the camera sits in direction
  /// (cos(el) sin(az), sin(el), cos(el) cos(az)) from the object, so (0, 0) looks along -z.
  double azimuth_deg = 30.0;
  double elevation_deg = 20.0;
  /// Direction the camera looks along (world coordinates); overrides azimuth/elevation.
  std::optional<Eigen::Vector3d> view_dir;
  /// World direction that appears upwards (projected orthogonally to the view direction).
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  /// Direction towards the (directional) light; default: towards the camera.
  std::optional<Eigen::Vector3d> light_dir;
  /// Fixed box to frame instead of the surface's own bounding box (for animations).
  std::optional<Eigen::AlignedBox3d> frame_box;
  /// Fraction of the image width / height left free on each side around the framed object.
  double margin = 0.05;

  Rgb background{255, 255, 255};
  Rgb base_color{170, 190, 220};
  /// Optional per-face colours (one per row of F), e.g. subdomain colours; empty: `base_color`.
  std::vector<Rgb> face_colors;
  Shading shading = Shading::flat;
  double ambient = 0.25;  ///< intensity = ambient + diffuse * max(0, n . l)
  double diffuse = 0.75;

  bool wireframe = false;        ///< draw the visible edges of every face on top
  Rgb wire_color{25, 25, 25};
  double wire_width = 1.0;       ///< in output pixels

  int supersample = 2;           ///< samples per pixel along each axis, 1..8
};

/// Checkerboard texture for render_checkerboard_surface.
struct Checkerboard {
  int squares = 20;  ///< squares across the longer side of the UV bounding box
  Rgb color_a{245, 245, 245};
  Rgb color_b{215, 65, 50};
  /// Fixed UV box instead of the UVs' own bounding box (keeps the squares still in animations).
  std::optional<Eigen::AlignedBox2d> uv_box;
};

/// Renders the triangles F (m x 3, 0-based) over the vertices V (n x 3).
/// Throws std::invalid_argument for V without 3 columns, F without 3 columns, `face_colors` of a
/// size other than 0 or F.rows(), or out-of-range image options.
Image render_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const RenderOptions& options = {});

/// As render_surface, the base colour replaced by a checkerboard looked up per pixel from the
/// per-vertex UVs (n x 2, interpolated barycentrically); `face_colors` is ignored. Vertices with
/// non-finite UVs skip their faces.
Image render_checkerboard_surface(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& UV,
                                  const RenderOptions& options = {}, const Checkerboard& checker = {});

/// Bounding box of the rows of V whose coordinates are all finite (empty box if there are none).
Eigen::AlignedBox3d bounding_box_3d(const Eigen::MatrixXd& V);  ///< V: n x 3
Eigen::AlignedBox2d bounding_box_2d(const Eigen::MatrixXd& V);  ///< V: n x 2 (or more; the first 2 used)

/// `box` grown by `fraction` of its diagonal on every side (an empty box stays empty).
template <int Dim>
Eigen::AlignedBox<double, Dim> padded(Eigen::AlignedBox<double, Dim> box, double fraction) {
  if (box.isEmpty()) return box;
  const double d = fraction * box.diagonal().norm();
  const auto pad = Eigen::Matrix<double, Dim, 1>::Constant(d);
  box.min() -= pad;
  box.max() += pad;
  return box;
}

}  // namespace dd_opt::render
