#pragma once
/// @file
/// Colour helpers for per-face colour arrays.

#include <dd_opt/render/image.hpp>

#include <Eigen/Core>

#include <vector>

namespace dd_opt::render {

/// The k-th colour of an endless sequence of well-separated, medium-light colours (k >= 0);
/// negative k gives grey. Meant for subdomain / label colours.
Rgb categorical_color(int k);

/// One colour per entry of `labels` (e.g. a subdomain per face): categorical_color(label).
std::vector<Rgb> label_colors(const Eigen::VectorXi& labels);

/// Per-face colours of a planar mesh (V n x 2, F m x 3): `flipped` for faces whose signed area
/// (counter-clockwise positive) is <= `min_area`, or that have an invalid index or a non-finite
/// vertex; `ok` otherwise.
std::vector<Rgb> flipped_face_colors(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F,
                                     Rgb ok = {170, 190, 220}, Rgb flipped = {220, 40, 40},
                                     double min_area = 0.0);

}  // namespace dd_opt::render
