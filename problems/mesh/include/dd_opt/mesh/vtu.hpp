#pragma once
/// @file
/// VTK XML UnstructuredGrid (.vtu) writer and ParaView time-series (.pvd) collections.

#include <dd_opt/mesh/mesh_error.hpp>

#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

namespace dd_opt::mesh {

/// Named arrays attached to the points or the cells of a .vtu file. Each array holds one value
/// (scalar) or one 3-vector (n x 2 input is padded with a zero z) per point or cell.
class VtuData {
 public:
  struct Array {
    std::string name;
    int components = 1;        ///< 1 or 3.
    bool integer = false;      ///< Int32 (from add_int) or Float64.
    Eigen::MatrixXd real;      ///< rows x components, when !integer.
    Eigen::VectorXi ints;      ///< when integer.
    Eigen::Index rows() const { return integer ? ints.size() : real.rows(); }
  };

  VtuData& add_scalar(std::string name, const Eigen::VectorXd& values);
  /// `values` is rows x 3, or rows x 2 (z = 0 is added).
  VtuData& add_vector(std::string name, const Eigen::MatrixXd& values);
  /// Integer cell or point data, e.g. a subdomain id.
  VtuData& add_int(std::string name, const Eigen::VectorXi& values);

  const std::vector<Array>& arrays() const { return arrays_; }
  bool empty() const { return arrays_.empty(); }

 private:
  std::vector<Array> arrays_;
};

/// How the .vtu arrays are stored.
enum class VtuEncoding {
  ascii,          ///< Readable text in each DataArray.
  appended_raw,   ///< Raw native-endian bytes in one `<AppendedData encoding="raw">` block
                  ///< (UInt64 byte-count headers); much faster to write and read.
};

/// Writes an UnstructuredGrid with the points `vertices` (n x 2 padded with z = 0, or n x 3)
/// and the cells `elements` (m x 4 tetrahedra, VTK type 10, or m x 3 triangles, type 5;
/// 0-based). `point_data` arrays must have n rows, `cell_data` arrays m rows.
/// Written to `path.tmp` and renamed. Throws std::invalid_argument for inconsistent sizes or
/// indices, MeshError if the file cannot be written.
void write_vtu(const std::filesystem::path& path, const Eigen::MatrixXd& vertices,
               const Eigen::MatrixXi& elements, const VtuData& point_data = {},
               const VtuData& cell_data = {}, VtuEncoding encoding = VtuEncoding::ascii);

/// A ParaView .pvd collection of time steps, rewritten (atomically, via `path.tmp`) on every
/// `add`, so that it is valid whenever a run stops.
class PvdSeries {
 public:
  struct Entry {
    double time;
    std::string file;  ///< As given to add(): normally relative to the .pvd's folder.
  };

  /// With `resume == false`, starts an empty series and writes it at once (replacing any file
  /// at `path`). With `resume == true`, reads an existing .pvd (any file of
  /// `<DataSet timestep="..." file="..."/>` entries, as this class writes) and continues it; a
  /// missing file starts an empty series. A malformed file is a MeshError naming its line.
  explicit PvdSeries(std::filesystem::path path, bool resume = false);

  /// Appends a time step and rewrites the file.
  void add(double time, const std::string& relative_vtu_file);
  /// Drops every entry with time > `time` and rewrites the file: used when a run resumes from
  /// a checkpoint at `time` and will write the later steps again.
  void drop_after(double time);

  const std::vector<Entry>& entries() const { return entries_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void write() const;
  std::filesystem::path path_;
  std::vector<Entry> entries_;
};

}  // namespace dd_opt::mesh
