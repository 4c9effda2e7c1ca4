// VTK XML UnstructuredGrid writer and ParaView .pvd collections.

#include "io_util.hpp"

#include <dd_opt/mesh/vtu.hpp>

#include <algorithm>
#include <optional>
#include <type_traits>
#include <stdexcept>

namespace dd_opt::mesh {

namespace {

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string xml_unescape(std::string_view s, bool& ok) {
  std::string out;
  ok = true;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '&') {
      out += s[i];
      continue;
    }
    const std::size_t semi = s.find(';', i);
    if (semi == std::string_view::npos) {
      ok = false;
      return out;
    }
    const std::string_view ent = s.substr(i + 1, semi - i - 1);
    if (ent == "amp") out += '&';
    else if (ent == "lt") out += '<';
    else if (ent == "gt") out += '>';
    else if (ent == "quot") out += '"';
    else if (ent == "apos") out += '\'';
    else {
      ok = false;
      return out;
    }
    i = semi;
  }
  return out;
}

const char* byte_order() { return std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian"; }

class VtuWriter {
 public:
  explicit VtuWriter(VtuEncoding enc) : enc_(enc) {}

  std::string& xml() { return xml_; }

  /// One DataArray of `rows` x `ncomp` values get(i, j) of C++ type T, VTK type `type`.
  template <class T, class Get>
  void array(const char* type, const std::string& name, int ncomp, Eigen::Index rows, Get get) {
    xml_ += "        <DataArray type=\"";
    xml_ += type;
    xml_ += '"';
    if (!name.empty()) xml_ += " Name=\"" + xml_escape(name) + '"';
    if (ncomp != 1) {
      xml_ += " NumberOfComponents=\"";
      xml_ += std::to_string(ncomp);
      xml_ += '"';
    }
    if (enc_ == VtuEncoding::ascii) {
      xml_ += " format=\"ascii\">\n";
      for (Eigen::Index i = 0; i < rows; ++i) {
        xml_ += "          ";
        for (int j = 0; j < ncomp; ++j) {
          if (j) xml_ += ' ';
          const T v = get(i, j);
          if constexpr (std::is_floating_point_v<T>) detail::append_double(xml_, v);
          else detail::append_int(xml_, static_cast<long long>(v));
        }
        xml_ += '\n';
      }
      xml_ += "        </DataArray>\n";
    } else {
      xml_ += " format=\"appended\" offset=\"";
      xml_ += std::to_string(appended_.size());
      xml_ += "\"/>\n";
      const std::uint64_t bytes = static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(ncomp) * sizeof(T);
      detail::append_binary<std::uint64_t>(appended_, bytes);
      appended_.reserve(appended_.size() + bytes);
      for (Eigen::Index i = 0; i < rows; ++i)
        for (int j = 0; j < ncomp; ++j) detail::append_binary<T>(appended_, get(i, j));
    }
  }

  void data_section(const char* tag, const VtuData& data) {
    if (data.empty()) return;
    xml_ += "      <";
    xml_ += tag;
    xml_ += ">\n";
    for (const auto& a : data.arrays()) {
      if (a.integer) {
        const auto& v = a.ints;
        array<std::int32_t>("Int32", a.name, 1, v.size(), [&](Eigen::Index i, int) { return v(i); });
      } else {
        const auto& v = a.real;
        array<double>("Float64", a.name, a.components, v.rows(), [&](Eigen::Index i, int j) { return v(i, j); });
      }
    }
    xml_ += "      </";
    xml_ += tag;
    xml_ += ">\n";
  }

  std::string finish() {
    xml_ += "    </Piece>\n  </UnstructuredGrid>\n";
    if (enc_ == VtuEncoding::appended_raw) {
      xml_ += "  <AppendedData encoding=\"raw\">\n_";
      xml_ += appended_;
      xml_ += "\n  </AppendedData>\n";
    }
    xml_ += "</VTKFile>\n";
    return std::move(xml_);
  }

 private:
  VtuEncoding enc_;
  std::string xml_;
  std::string appended_;
};

void check_data(const VtuData& data, Eigen::Index rows, const char* what) {
  for (const auto& a : data.arrays())
    if (a.rows() != rows)
      throw std::invalid_argument(std::string("write_vtu: ") + what + " array '" + a.name + "' has " +
                                  std::to_string(a.rows()) + " rows, expected " + std::to_string(rows));
}

}  // namespace

VtuData& VtuData::add_scalar(std::string name, const Eigen::VectorXd& values) {
  Array a;
  a.name = std::move(name);
  a.components = 1;
  a.real = values;
  arrays_.push_back(std::move(a));
  return *this;
}

VtuData& VtuData::add_vector(std::string name, const Eigen::MatrixXd& values) {
  if (values.cols() != 2 && values.cols() != 3)
    throw std::invalid_argument("VtuData::add_vector: '" + name + "' must have 2 or 3 columns");
  Array a;
  a.name = std::move(name);
  a.components = 3;
  a.real = Eigen::MatrixXd::Zero(values.rows(), 3);
  a.real.leftCols(values.cols()) = values;
  arrays_.push_back(std::move(a));
  return *this;
}

VtuData& VtuData::add_int(std::string name, const Eigen::VectorXi& values) {
  Array a;
  a.name = std::move(name);
  a.components = 1;
  a.integer = true;
  a.ints = values;
  arrays_.push_back(std::move(a));
  return *this;
}

void write_vtu(const std::filesystem::path& path, const Eigen::MatrixXd& vertices, const Eigen::MatrixXi& elements,
               const VtuData& point_data, const VtuData& cell_data, VtuEncoding encoding) {
  const Eigen::Index n = vertices.rows(), m = elements.rows();
  if (vertices.cols() != 2 && vertices.cols() != 3) throw std::invalid_argument("write_vtu: vertices must be n x 2 or n x 3");
  if (elements.cols() != 3 && elements.cols() != 4)
    throw std::invalid_argument("write_vtu: elements must be m x 3 (triangles) or m x 4 (tetrahedra)");
  if (elements.size() > 0 && (elements.minCoeff() < 0 || elements.maxCoeff() >= n))
    throw std::invalid_argument("write_vtu: element vertex index out of range");
  check_data(point_data, n, "point");
  check_data(cell_data, m, "cell");
  const int k = static_cast<int>(elements.cols());
  const std::uint8_t cell_type = k == 4 ? 10 : 5;  // VTK_TETRA, VTK_TRIANGLE

  VtuWriter w(encoding);
  std::string& x = w.xml();
  x += "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"";
  x += byte_order();
  x += "\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"" + std::to_string(n) +
       "\" NumberOfCells=\"" + std::to_string(m) + "\">\n";
  w.data_section("PointData", point_data);
  w.data_section("CellData", cell_data);
  x += "      <Points>\n";
  w.array<double>("Float64", "Points", 3, n,
                  [&](Eigen::Index i, int j) { return j < vertices.cols() ? vertices(i, j) : 0.0; });
  x += "      </Points>\n      <Cells>\n";
  w.array<std::int64_t>("Int64", "connectivity", k, m, [&](Eigen::Index i, int j) { return elements(i, j); });
  w.array<std::int64_t>("Int64", "offsets", 1, m, [&](Eigen::Index i, int) { return (i + 1) * k; });
  w.array<std::uint8_t>("UInt8", "types", 1, m, [&](Eigen::Index, int) { return cell_type; });
  x += "      </Cells>\n";
  detail::write_file_atomic(path, w.finish());
}

// ---------------------------------------------------------------------------------------------
// PvdSeries

PvdSeries::PvdSeries(std::filesystem::path path, bool resume) : path_(std::move(path)) {
  std::error_code ec;
  if (!resume || !std::filesystem::exists(path_, ec)) {
    write();
    return;
  }
  const std::string name = path_.string();
  const detail::FileBuffer buffer = detail::read_file(path_);
  const std::string_view data = buffer;
  auto line_of = [&](std::size_t pos) {
    return static_cast<std::uint64_t>(1 + std::count(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
  };
  const std::size_t root = data.find("<VTKFile");
  if (root == std::string::npos || data.find("type=\"Collection\"", root) == std::string::npos)
    throw MeshError::in_file(name, "not a ParaView collection", "<VTKFile type=\"Collection\" ...>");
  if (data.find("</VTKFile>", root) == std::string::npos)
    throw MeshError::at_line(name, line_of(data.size()), "file ends before </VTKFile>", "a complete .pvd file");
  for (std::size_t at = data.find("<DataSet", root); at != std::string::npos; at = data.find("<DataSet", at + 1)) {
    const std::size_t close = data.find('>', at);
    if (close == std::string::npos)
      throw MeshError::at_line(name, line_of(at), "unterminated <DataSet> element", "'/>'");
    const std::string_view elem(data.data() + at, close - at);
    auto attribute = [&](std::string_view key) -> std::optional<std::string> {
      const std::string pat = std::string(key) + "=\"";
      std::size_t p = elem.find(pat);
      while (p != std::string_view::npos && !detail::is_space(elem[p - 1])) p = elem.find(pat, p + 1);
      if (p == std::string_view::npos) return std::nullopt;
      const std::size_t b = p + pat.size();
      const std::size_t e = elem.find('"', b);
      if (e == std::string_view::npos) return std::nullopt;
      bool ok = true;
      std::string v = xml_unescape(elem.substr(b, e - b), ok);
      if (!ok) throw MeshError::at_line(name, line_of(at), "bad XML entity in " + std::string(key), "&amp; &lt; &gt; &quot; or &apos;");
      return v;
    };
    const auto t = attribute("timestep");
    const auto f = attribute("file");
    if (!t || !f)
      throw MeshError::at_line(name, line_of(at), "<DataSet> without timestep or file attribute",
                               "<DataSet timestep=\"...\" file=\"...\"/>");
    double time = 0;
    const char* b = t->data();
    const char* e = b + t->size();
    const auto r = std::from_chars(b, e, time);
    if (r.ec != std::errc() || r.ptr != e || t->empty())
      throw MeshError::at_line(name, line_of(at), "timestep " + detail::quote(*t) + " is not a number", "a number");
    entries_.push_back(Entry{time, *f});
  }
}

void PvdSeries::add(double time, const std::string& relative_vtu_file) {
  entries_.push_back(Entry{time, relative_vtu_file});
  write();
}

void PvdSeries::drop_after(double time) {
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.time > time; }),
                 entries_.end());
  write();
}

void PvdSeries::write() const {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"";
  out += byte_order();
  out += "\">\n  <Collection>\n";
  for (const Entry& e : entries_) {
    out += "    <DataSet timestep=\"";
    detail::append_double(out, e.time);
    out += "\" group=\"\" part=\"0\" file=\"" + xml_escape(e.file) + "\"/>\n";
  }
  out += "  </Collection>\n</VTKFile>\n";
  detail::write_file_atomic(path_, out);
}

}  // namespace dd_opt::mesh
