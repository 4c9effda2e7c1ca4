#include "dd_opt/deform/handles.hpp"

#include "dd_opt/mesh/geometry.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace dd_opt::deform {

namespace {

std::string at_line(const std::string& name, long line, const std::string& msg) {
  return name + ":" + std::to_string(line) + ": " + msg;
}

/// Parses one number token; false (and no value) unless the whole token is a number.
bool parse_double(const std::string& token, double& value) {
  if (token.empty()) return false;
  std::size_t used = 0;
  try {
    value = std::stod(token, &used);
  } catch (const std::exception&) {
    // stod rejects "nan"/"inf" spellings it does not know and out-of-range values alike.
    return false;
  }
  return used == token.size();
}

constexpr std::array<std::string_view, 5> kScriptNames = {"stretch", "squash", "shear", "bend", "twist"};

int parse_axis(const std::string& t) {
  if (t == "x") return 0;
  if (t == "y") return 1;
  if (t == "z") return 2;
  return -1;
}

}  // namespace

Handles parse_handles(std::istream& in, const std::string& name, Index num_vertices, int dim) {
  if (dim != 2 && dim != 3) throw DeformError(name + ": handles need dimension 2 or 3, got " + std::to_string(dim));
  std::vector<Index> vertices;
  std::vector<Eigen::VectorXd> targets;
  std::map<Index, long> first_line;
  std::string raw;
  long line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (const auto hash = raw.find('#'); hash != std::string::npos) raw.resize(hash);
    std::istringstream fields(raw);
    std::vector<std::string> tok;
    for (std::string t; fields >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    if (static_cast<int>(tok.size()) != dim + 1)
      throw DeformError(at_line(name, line,
                                "expected `vertex_index` and " + std::to_string(dim) + " target coordinates, got " +
                                    std::to_string(tok.size()) + " fields"));
    double index_value = 0.0;
    if (!parse_double(tok[0], index_value) || index_value != std::floor(index_value))
      throw DeformError(at_line(name, line, "vertex index \"" + tok[0] + "\" is not an integer"));
    if (index_value < 0 || index_value >= static_cast<double>(num_vertices))
      throw DeformError(at_line(name, line,
                                "vertex index " + tok[0] + " is out of range (the mesh has " +
                                    std::to_string(num_vertices) + " vertices, 0-based)"));
    const Index v = static_cast<Index>(index_value);
    Eigen::VectorXd target(dim);
    for (int k = 0; k < dim; ++k) {
      double value = 0.0;
      if (!parse_double(tok[k + 1], value))
        throw DeformError(at_line(name, line, "target coordinate \"" + tok[k + 1] + "\" is not a number"));
      if (!std::isfinite(value))
        throw DeformError(at_line(name, line, "target coordinate " + tok[k + 1] + " is not finite"));
      target[k] = value;
    }
    if (auto [it, inserted] = first_line.emplace(v, line); !inserted)
      throw DeformError(at_line(name, line,
                                "vertex " + std::to_string(v) + " is listed twice (first on line " +
                                    std::to_string(it->second) + ")"));
    vertices.push_back(v);
    targets.push_back(std::move(target));
  }
  if (in.bad()) throw DeformError(name + ": read error");
  if (vertices.empty()) throw DeformError(name + ": no handle in the file");
  Handles h;
  h.vertices = std::move(vertices);
  h.targets.resize(h.size(), dim);
  for (Index k = 0; k < h.size(); ++k) h.targets.row(k) = targets[static_cast<size_t>(k)].transpose();
  return h;
}

Handles read_handles(const std::filesystem::path& path, Index num_vertices, int dim) {
  std::ifstream in(path);
  if (!in) throw DeformError(path.string() + ": cannot open the handle file");
  return parse_handles(in, path.string(), num_vertices, dim);
}

SlabRule parse_slab_rule(std::string_view text, int dim) {
  const std::string where = "rule \"" + std::string(text) + "\"";
  std::istringstream in{std::string(text)};
  std::vector<std::string> tok;
  for (std::string t; in >> t;) tok.push_back(t);
  auto fail = [&](const std::string& msg) -> DeformError {
    return DeformError(where + ": " + msg +
                       " (expected `AXIS min|max RATIO [translate TX TY [TZ]] [rotate DEG [AXIS]] [scale S]`)");
  };
  if (tok.size() < 3) throw fail("too few fields");
  SlabRule r;
  r.axis = parse_axis(tok[0]);
  if (r.axis < 0 || r.axis >= dim) throw fail("axis \"" + tok[0] + "\" is not one of x, y" + (dim == 3 ? ", z" : ""));
  if (tok[1] == "min")
    r.side = SlabSide::kMin;
  else if (tok[1] == "max")
    r.side = SlabSide::kMax;
  else
    throw fail("side \"" + tok[1] + "\" is not min or max");
  if (!parse_double(tok[2], r.ratio) || !(r.ratio > 0.0 && r.ratio < 0.5))
    throw fail("ratio \"" + tok[2] + "\" is not a number in (0, 0.5)");
  auto number = [&](std::size_t i, const char* what) {
    double v = 0.0;
    if (i >= tok.size() || !parse_double(tok[i], v) || !std::isfinite(v))
      throw fail(std::string(what) + " needs a finite number" + (i < tok.size() ? ", got \"" + tok[i] + "\"" : ""));
    return v;
  };
  for (std::size_t i = 3; i < tok.size();) {
    if (tok[i] == "translate") {
      for (int k = 0; k < dim; ++k) r.translate[k] = number(i + 1 + k, "translate");
      i += 1 + dim;
    } else if (tok[i] == "rotate") {
      r.rotate_deg = number(i + 1, "rotate");
      i += 2;
      if (i < tok.size() && parse_axis(tok[i]) >= 0) {
        if (dim == 2 && tok[i] != "z") throw fail("in 2D rotations are about z");
        r.rotate_axis = parse_axis(tok[i]);
        ++i;
      }
    } else if (tok[i] == "scale") {
      r.scale = number(i + 1, "scale");
      if (!(r.scale > 0.0)) throw fail("scale must be > 0");
      i += 2;
    } else {
      throw fail("unknown field \"" + tok[i] + "\"");
    }
  }
  return r;
}

std::span<const std::string_view> script_names() { return kScriptNames; }

std::vector<SlabRule> script_rules(std::string_view name, double amount, double ratio, int dim,
                                   const Eigen::MatrixXd& rest) {
  if (!(ratio > 0.0 && ratio < 0.5))
    throw DeformError("handle ratio " + std::to_string(ratio) + " is outside (0, 0.5)");
  if (rest.rows() == 0) throw DeformError("script \"" + std::string(name) + "\": the mesh has no vertex");
  const double dx = rest.col(0).maxCoeff() - rest.col(0).minCoeff();
  auto value = [&](double fallback) { return std::isnan(amount) ? fallback : amount; };
  SlabRule lo, hi;
  lo.ratio = hi.ratio = ratio;
  lo.side = SlabSide::kMin;
  hi.side = SlabSide::kMax;
  if (name == "stretch" || name == "squash") {
    const double a = value(name == "stretch" ? 0.5 : 0.2) * (name == "stretch" ? 1.0 : -1.0);
    lo.translate.x() = -0.5 * a * dx;
    hi.translate.x() = 0.5 * a * dx;
  } else if (name == "shear") {
    hi.translate.y() = value(0.3) * dx;
  } else if (name == "bend") {
    hi.rotate_deg = value(90.0);
    hi.rotate_axis = 2;
  } else if (name == "twist") {
    if (dim != 3) throw DeformError("script \"twist\" rotates about the x axis and needs a 3D (tet) mesh");
    lo.rotate_deg = -0.5 * value(180.0);
    hi.rotate_deg = 0.5 * value(180.0);
    lo.rotate_axis = hi.rotate_axis = 0;
  } else {
    std::string known;
    for (auto n : kScriptNames) known += (known.empty() ? "" : ", ") + std::string(n);
    throw DeformError("unknown script \"" + std::string(name) + "\" (known: " + known + ")");
  }
  if (!std::isfinite(amount) && !std::isnan(amount))
    throw DeformError("script \"" + std::string(name) + "\": the amount must be finite");
  return {lo, hi};
}

Handles handles_from_rules(const Eigen::MatrixXd& rest, const std::vector<SlabRule>& rules) {
  const int dim = static_cast<int>(rest.cols());
  if (dim != 2 && dim != 3) throw DeformError("slab rules need 2D or 3D vertices");
  if (rules.empty()) throw DeformError("no handle rule given");
  const Index n = static_cast<Index>(rest.rows());
  std::vector<char> taken(static_cast<size_t>(n), 0);
  Handles h;
  std::vector<Eigen::VectorXd> targets;
  for (std::size_t r = 0; r < rules.size(); ++r) {
    const SlabRule& rule = rules[r];
    const std::string where = "handle rule " + std::to_string(r + 1);
    if (rule.axis < 0 || rule.axis >= dim) throw DeformError(where + ": axis out of range for a " + std::to_string(dim) + "D mesh");
    if (!(rule.ratio > 0.0 && rule.ratio < 0.5)) throw DeformError(where + ": ratio must be in (0, 0.5)");
    if (!(rule.scale > 0.0) || !std::isfinite(rule.scale)) throw DeformError(where + ": scale must be finite and > 0");
    if (!rule.translate.allFinite() || !std::isfinite(rule.rotate_deg))
      throw DeformError(where + ": the transform must be finite");
    // The original's slab selection works on x; other axes are moved into column 0 for it.
    Eigen::MatrixXd permuted = rest;
    permuted.col(0).swap(permuted.col(rule.axis));
    const auto [lo, hi] = mesh::select_border_slabs(permuted, rule.ratio);
    const std::vector<Index>& slab = rule.side == SlabSide::kMin ? lo : hi;
    if (slab.empty()) throw DeformError(where + ": the slab selects no vertex (is the extent along its axis zero?)");
    Eigen::VectorXd c = Eigen::VectorXd::Zero(dim);
    for (Index v : slab) c += rest.row(v).transpose();
    c /= static_cast<double>(slab.size());
    const double angle = rule.rotate_deg * M_PI / 180.0;
    Eigen::MatrixXd R;
    if (dim == 2) {
      R = Eigen::Rotation2Dd(angle).toRotationMatrix();
    } else {
      R = Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(rule.rotate_axis)).toRotationMatrix();
    }
    for (Index v : slab) {
      if (taken[v]) continue;
      taken[v] = 1;
      const Eigen::VectorXd p = rest.row(v).transpose();
      targets.push_back(c + R * (rule.scale * (p - c)) + rule.translate.head(dim));
      h.vertices.push_back(v);
    }
  }
  h.targets.resize(h.size(), dim);
  for (Index k = 0; k < h.size(); ++k) h.targets.row(k) = targets[static_cast<size_t>(k)].transpose();
  return h;
}

void validate_handles(const Handles& h, Index num_vertices, int dim, const std::string& name) {
  if (h.size() == 0) throw DeformError(name + ": no handle");
  if (h.targets.rows() != h.size() || h.targets.cols() != dim)
    throw DeformError(name + ": targets must be " + std::to_string(h.size()) + " x " + std::to_string(dim) + ", got " +
                      std::to_string(h.targets.rows()) + " x " + std::to_string(h.targets.cols()));
  std::vector<char> seen(static_cast<size_t>(std::max<Index>(num_vertices, 0)), 0);
  for (Index k = 0; k < h.size(); ++k) {
    const Index v = h.vertices[static_cast<size_t>(k)];
    if (v < 0 || v >= num_vertices)
      throw DeformError(name + ": handle " + std::to_string(k) + " refers to vertex " + std::to_string(v) +
                        ", outside [0, " + std::to_string(num_vertices) + ")");
    if (seen[v]) throw DeformError(name + ": vertex " + std::to_string(v) + " is a handle twice");
    seen[v] = 1;
    if (!h.targets.row(k).allFinite())
      throw DeformError(name + ": the target of vertex " + std::to_string(v) + " is not finite");
  }
}

}  // namespace dd_opt::deform
