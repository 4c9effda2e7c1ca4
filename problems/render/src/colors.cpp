#include <dd_opt/render/colors.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dd_opt::render {

namespace {

Rgb hsv(double h, double s, double v) {
  h = (h - std::floor(h)) * 6.0;
  const int sector = std::min(5, static_cast<int>(h));
  const double f = h - sector;
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = 0, g = 0, b = 0;
  switch (sector) {
    case 0: r = v; g = t; b = p; break;
    case 1: r = q; g = v; b = p; break;
    case 2: r = p; g = v; b = t; break;
    case 3: r = p; g = q; b = v; break;
    case 4: r = t; g = p; b = v; break;
    default: r = v; g = p; b = q; break;
  }
  auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  return {byte(r), byte(g), byte(b)};
}

}  // namespace

Rgb categorical_color(int k) {
  if (k < 0) return {150, 150, 150};
  // Hues stepped by the golden ratio never repeat and stay far apart for neighbouring k;
  // saturation and value alternate so that close hues still differ.
  const double hue = 0.58 + 0.6180339887498949 * k;
  const double sat = (k % 2 == 0) ? 0.60 : 0.45;
  const double val = (k % 3 == 0) ? 0.93 : ((k % 3 == 1) ? 0.80 : 0.87);
  return hsv(hue, sat, val);
}

std::vector<Rgb> label_colors(const Eigen::VectorXi& labels) {
  std::vector<Rgb> out(static_cast<std::size_t>(labels.size()));
  for (Eigen::Index i = 0; i < labels.size(); ++i) out[std::size_t(i)] = categorical_color(labels[i]);
  return out;
}

std::vector<Rgb> flipped_face_colors(const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, Rgb ok, Rgb flipped,
                                     double min_area) {
  if (V.cols() < 2) throw std::invalid_argument("dd_opt::render::flipped_face_colors: V needs 2 columns");
  if (F.cols() != 3) throw std::invalid_argument("dd_opt::render::flipped_face_colors: F needs 3 columns");
  std::vector<Rgb> out(static_cast<std::size_t>(F.rows()), flipped);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (a < 0 || b < 0 || c < 0 || a >= V.rows() || b >= V.rows() || c >= V.rows()) continue;
    const double area = 0.5 * ((V(b, 0) - V(a, 0)) * (V(c, 1) - V(a, 1)) - (V(b, 1) - V(a, 1)) * (V(c, 0) - V(a, 0)));
    if (std::isfinite(area) && area > min_area) out[std::size_t(f)] = ok;
  }
  return out;
}

}  // namespace dd_opt::render
