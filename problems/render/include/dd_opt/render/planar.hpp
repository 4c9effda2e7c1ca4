#pragma once
/// @file
/// Flat pictures of planar triangle meshes: UV layouts, 2D deformations.
///
/// The mesh (or `frame_box`) is fitted into the image with equal scale on both axes, +y up, a
/// `margin` fraction left free on each side. Triangles are filled in index order (a later one
/// covers an earlier one where they overlap), then every edge is drawn once on top as an
/// anti-aliased line. Triangles with an index out of range or a non-finite vertex are skipped, and
/// so are their edges; zero-area triangles are not filled but their edges are drawn.

#include <dd_opt/render/image.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace dd_opt::render {

struct Planar2DOptions {
  int width = 800;
  int height = 600;
  double margin = 0.05;  ///< fraction of the image width / height left free on each side
  /// Fixed region to frame instead of the mesh's bounding box (for animations).
  std::optional<Eigen::AlignedBox2d> frame_box;

  Rgb background{255, 255, 255};
  Rgb fill{170, 190, 220};
  /// Optional per-face fill colours (one per row of F), e.g. flipped_face_colors(...).
  std::vector<Rgb> face_colors;

  bool draw_edges = true;
  Rgb edge_color{40, 40, 40};
  double edge_width = 1.0;  ///< in output pixels

  int supersample = 2;  ///< samples per pixel along each axis, 1..8
};

/// Renders the triangles F (m x 3) over the planar vertices V (n x 2; extra columns are ignored).
/// Throws std::invalid_argument for V with fewer than 2 columns, F without 3 columns,
/// `face_colors` of a size other than 0 or F.rows(), or out-of-range image options.
Image render_planar_mesh(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Planar2DOptions& options = {});

}  // namespace dd_opt::render
