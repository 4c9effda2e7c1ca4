#pragma once
/// @file
/// Handles of a deformation problem: vertices whose every coordinate is prescribed.
///
/// Two sources:
///  * a **handle file** (`read_handles`): one handle per line, `vertex_index target_x target_y
///    [target_z]` (0-based vertex index, d target coordinates), `#` starts a comment, blank lines
///    are skipped — the format of `data/gecko_constraints.txt`;
///  * **slab rules** (`handles_from_rules`): the vertices of a bounding-box slab (as the original
///    DOT scripts select their borders, mesh::select_border_slabs) moved by a rigid
///    transform with optional scaling; `script_rules` gives named presets (stretch, squash,
///    shear, bend, twist).
///
/// Every problem with the input is a `DeformError` whose message names the file and line (or the
/// rule text): index out of range, non-numeric or non-finite value, wrong number of fields, a
/// vertex given twice, an empty file or slab.

#include "dd_opt/core/types.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <istream>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dd_opt::deform {

/// Bad deformation input (handle file, rule, script, option); `what()` names the culprit.
class DeformError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Prescribed vertices and their targets (row k of `targets` is the target of `vertices[k]`).
struct Handles {
  std::vector<Index> vertices;  ///< distinct, in [0, n)
  Eigen::MatrixXd targets;      ///< |vertices| × d
  Index size() const { return static_cast<Index>(vertices.size()); }
};

/// Reads a handle file for a mesh of `num_vertices` vertices in dimension `dim` (2 or 3).
/// @throws DeformError "path:LINE: message" for a malformed line, an index outside
///         [0, num_vertices), a NaN/infinite target, a vertex listed twice (naming both lines),
///         or "path: ..." when the file cannot be read or holds no handle.
Handles read_handles(const std::filesystem::path& path, Index num_vertices, int dim);
/// The same from a stream; `name` is used in messages in place of the path.
Handles parse_handles(std::istream& in, const std::string& name, Index num_vertices, int dim);

/// Which end of an axis a slab is at.
enum class SlabSide { kMin, kMax };

/// One selection rule: the vertices in the slab of relative width `ratio` at one end of the rest
/// bounding box along `axis` (strictly below min + ratio·extent, or strictly above
/// max − ratio·extent), moved to
///
///     target = c + R (scale · (p − c)) + translate
///
/// with c the slab's rest centroid and R the rotation by `rotate_deg` degrees about the axis
/// `rotate_axis` through c (in 2D always about z). With the default transform the slab is held
/// at rest.
struct SlabRule {
  int axis = 0;                    ///< 0 = x, 1 = y, 2 = z
  SlabSide side = SlabSide::kMin;
  double ratio = 0.02;             ///< in (0, 0.5)
  Eigen::Vector3d translate = Eigen::Vector3d::Zero();  ///< z ignored in 2D
  double rotate_deg = 0.0;
  int rotate_axis = 2;             ///< 3D only: 0, 1 or 2 (default z)
  double scale = 1.0;              ///< > 0
};

/// Parses `AXIS SIDE RATIO [translate TX TY [TZ]] [rotate DEG [AXIS]] [scale S]`, e.g.
/// `"x max 0.02 translate 10 0"` or `"x min 0.05 rotate -90 x"`. AXIS is x, y or z, SIDE min or
/// max. @throws DeformError naming the rule text and the bad field.
SlabRule parse_slab_rule(std::string_view text, int dim);

/// Named presets (all on the x-axis slabs of relative width `ratio`; Δx = the x extent):
///
/// | name | min slab | max slab | `amount` (default) |
/// |---|---|---|---|
/// | `stretch` | translate −a·Δx/2 in x | translate +a·Δx/2 | a = relative elongation (0.5) |
/// | `squash` | translate +a·Δx/2 | translate −a·Δx/2 | a = relative shortening (0.2) |
/// | `shear` | at rest | translate a·Δx in y | a (0.3) |
/// | `bend` | at rest | rotate by a degrees about z through its centroid | a = degrees (90) |
/// | `twist` (3D) | rotate −a/2 degrees about x | rotate +a/2 about x | a = degrees (180) |
///
/// `amount` NaN selects the default. @throws DeformError for an unknown name (listing the known
/// ones), twist in 2D, or a ratio outside (0, 0.5).
std::vector<SlabRule> script_rules(std::string_view name, double amount, double ratio, int dim,
                                   const Eigen::MatrixXd& rest_vertices);
/// The preset names, in the table's order.
std::span<const std::string_view> script_names();

/// The handles selected and moved by `rules` on `rest_vertices` (n × d). A vertex selected by
/// several rules takes the first rule's target. @throws DeformError for an empty slab, a bad
/// axis/ratio/scale, or no vertex selected at all.
Handles handles_from_rules(const Eigen::MatrixXd& rest_vertices, const std::vector<SlabRule>& rules);

/// Checks sizes, ranges, finiteness and distinctness (`name` prefixes the messages).
void validate_handles(const Handles& handles, Index num_vertices, int dim, const std::string& name);

}  // namespace dd_opt::deform
