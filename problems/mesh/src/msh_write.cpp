// Gmsh MSH writer (2.2, 4.0, 4.1; ASCII and binary).

#include "io_util.hpp"

#include <dd_opt/mesh/msh.hpp>

#include <stdexcept>

namespace dd_opt::mesh {

namespace {

using detail::append_binary;
using detail::append_double;
using detail::append_int;

class MshWriter {
 public:
  MshWriter(const SimplexMesh& mesh, MshVersion version, bool binary, int size_bytes)
      : mesh_(mesh), version_(version), binary_(binary), size_bytes_(size_bytes) {
    n_ = mesh.vertices.rows();
    m_ = mesh.elements.rows();
    type_ = mesh.dim == 3 ? 4 : 2;
    k_ = mesh.dim + 1;
  }

  std::string write() {
    header();
    physical_names();
    if (version_ == MshVersion::v2_2) {
      nodes_v2();
      elements_v2();
    } else {
      entities_v4();
      nodes_v4();
      elements_v4();
    }
    return std::move(out_);
  }

 private:
  double coord(Eigen::Index i, int j) const { return j < mesh_.dim ? mesh_.vertices(i, j) : 0.0; }
  void text(std::string_view s) { out_.append(s); }
  void num(long long v) { append_int(out_, v); }
  void real(double v) { append_double(out_, v); }
  void sep() { out_ += ' '; }
  void nl() { out_ += '\n'; }
  void i32(long long v) { append_binary<std::int32_t>(out_, static_cast<std::int32_t>(v)); }
  void f64(double v) { append_binary<double>(out_, v); }
  void size(unsigned long long v) {
    if (size_bytes_ == 4) append_binary<std::uint32_t>(out_, static_cast<std::uint32_t>(v));
    else append_binary<std::uint64_t>(out_, static_cast<std::uint64_t>(v));
  }
  // A field that is an int in text and an int32 in binary.
  void field_int(long long v) {
    if (binary_) {
      i32(v);
    } else {
      num(v);
      sep();
    }
  }
  void field_size(unsigned long long v) {
    if (binary_) {
      size(v);
    } else {
      num(static_cast<long long>(v));
      sep();
    }
  }
  void field_real(double v) {
    if (binary_) {
      f64(v);
    } else {
      real(v);
      sep();
    }
  }
  // Ends a text line (replacing the trailing space).
  void end_line() {
    if (binary_) return;
    if (!out_.empty() && out_.back() == ' ') out_.back() = '\n';
    else nl();
  }
  void end_binary_block() {
    if (binary_) nl();
  }

  void header() {
    text("$MeshFormat\n");
    text(version_ == MshVersion::v2_2 ? "2.2" : version_ == MshVersion::v4_0 ? "4" : "4.1");
    text(binary_ ? " 1 " : " 0 ");
    num(version_ == MshVersion::v2_2 ? 8 : size_bytes_);
    nl();
    if (binary_) {
      i32(1);
      nl();
    }
    text("$EndMeshFormat\n");
  }

  void physical_names() {
    text("$PhysicalNames\n2\n0 1 \"corner\"\n");
    num(mesh_.dim);
    text(" 2 \"domain\"\n$EndPhysicalNames\n");
  }

  void nodes_v2() {
    text("$Nodes\n");
    num(n_);
    nl();
    for (Eigen::Index i = 0; i < n_; ++i) {
      if (binary_) {
        i32(i + 1);
        for (int j = 0; j < 3; ++j) f64(coord(i, j));
      } else {
        num(i + 1);
        for (int j = 0; j < 3; ++j) {
          sep();
          real(coord(i, j));
        }
        nl();
      }
    }
    end_binary_block();
    text("$EndNodes\n");
  }

  void elements_v2() {
    text("$Elements\n");
    num(m_ + 1);
    nl();
    if (binary_) {
      // Point element, then the simplices in groups of at most 1000 (several group headers).
      i32(15), i32(1), i32(2);
      i32(1), i32(1), i32(1), i32(1);
      for (Eigen::Index start = 0; start < m_; start += 1000) {
        const Eigen::Index count = std::min<Eigen::Index>(1000, m_ - start);
        i32(type_), i32(count), i32(2);
        for (Eigen::Index e = start; e < start + count; ++e) {
          i32(e + 2), i32(2), i32(1);
          for (int j = 0; j < k_; ++j) i32(mesh_.elements(e, j) + 1);
        }
      }
      nl();
    } else {
      text("1 15 2 1 1 1\n");
      for (Eigen::Index e = 0; e < m_; ++e) {
        num(e + 2);
        sep();
        num(type_);
        text(" 2 2 1");
        for (int j = 0; j < k_; ++j) {
          sep();
          num(mesh_.elements(e, j) + 1);
        }
        nl();
      }
    }
    text("$EndElements\n");
  }

  void entities_v4() {
    const bool v41 = version_ == MshVersion::v4_1;
    text("$Entities\n");
    const int d = mesh_.dim;
    field_size(1);
    field_size(0);
    field_size(d == 2 ? 1 : 0);
    field_size(d == 3 ? 1 : 0);
    end_line();
    // The point entity (tag 1) at the first vertex, physical 1.
    field_int(1);
    for (int rep = 0; rep < (v41 ? 1 : 2); ++rep)
      for (int j = 0; j < 3; ++j) field_real(n_ ? coord(0, j) : 0.0);
    field_size(1);
    field_int(1);
    end_line();
    // The domain entity (tag 1) with its bounding box, physical 2, no bounding entities.
    field_int(1);
    for (int j = 0; j < 3; ++j) field_real(n_ ? (j < d ? mesh_.vertices.col(j).minCoeff() : 0.0) : 0.0);
    for (int j = 0; j < 3; ++j) field_real(n_ ? (j < d ? mesh_.vertices.col(j).maxCoeff() : 0.0) : 0.0);
    field_size(1);
    field_int(2);
    field_size(0);
    end_line();
    end_binary_block();
    text("$EndEntities\n");
  }

  // Entity block header; 4.0 is (tag, dim, ...), 4.1 is (dim, tag, ...).
  void block_header(int entity_dim, int entity_tag, int third, unsigned long long count) {
    if (version_ == MshVersion::v4_1) {
      field_int(entity_dim);
      field_int(entity_tag);
    } else {
      field_int(entity_tag);
      field_int(entity_dim);
    }
    field_int(third);
    field_size(count);
    end_line();
  }

  void nodes_v4() {
    const bool v41 = version_ == MshVersion::v4_1;
    text("$Nodes\n");
    const Eigen::Index rest = n_ > 0 ? n_ - 1 : 0;
    field_size(n_ > 0 ? 2 : 0);
    field_size(n_);
    if (v41) {
      field_size(n_ > 0 ? 1 : 0);
      field_size(n_);
    }
    end_line();
    auto block = [&](int edim, Eigen::Index first, Eigen::Index count) {
      block_header(edim, 1, 0, count);
      if (v41) {
        for (Eigen::Index i = first; i < first + count; ++i) {
          if (binary_) size(i + 1);
          else num(i + 1), nl();
        }
        for (Eigen::Index i = first; i < first + count; ++i) {
          for (int j = 0; j < 3; ++j) field_real(coord(i, j));
          end_line();
        }
      } else {
        for (Eigen::Index i = first; i < first + count; ++i) {
          field_int(i + 1);
          for (int j = 0; j < 3; ++j) field_real(coord(i, j));
          end_line();
        }
      }
    };
    if (n_ > 0) {
      block(0, 0, 1);
      block(mesh_.dim, 1, rest);
    }
    end_binary_block();
    text("$EndNodes\n");
  }

  void elements_v4() {
    const bool v41 = version_ == MshVersion::v4_1;
    text("$Elements\n");
    field_size(2);
    field_size(m_ + 1);
    if (v41) {
      field_size(1);
      field_size(m_ + 1);
    }
    end_line();
    auto tag = [&](long long v) {
      if (v41) field_size(static_cast<unsigned long long>(v));
      else field_int(v);
    };
    block_header(0, 1, 15, 1);
    tag(1);
    tag(1);
    end_line();
    block_header(mesh_.dim, 1, type_, m_);
    for (Eigen::Index e = 0; e < m_; ++e) {
      tag(e + 2);
      for (int j = 0; j < k_; ++j) tag(mesh_.elements(e, j) + 1);
      end_line();
    }
    end_binary_block();
    text("$EndElements\n");
  }

  const SimplexMesh& mesh_;
  MshVersion version_;
  bool binary_;
  int size_bytes_;
  Eigen::Index n_, m_;
  int type_, k_;
  std::string out_;
};

}  // namespace

void write_msh(const std::filesystem::path& path, const SimplexMesh& mesh, MshVersion version, bool binary,
               int size_bytes) {
  if (mesh.dim != 2 && mesh.dim != 3) throw std::invalid_argument("write_msh: dim must be 2 or 3");
  if (mesh.vertices.cols() != mesh.dim || mesh.elements.cols() != mesh.dim + 1)
    throw std::invalid_argument("write_msh: vertices must be n x dim and elements m x (dim + 1)");
  if (size_bytes != 4 && size_bytes != 8) throw std::invalid_argument("write_msh: size_bytes must be 4 or 8");
  if (version == MshVersion::v2_2 && size_bytes != 8)
    throw std::invalid_argument("write_msh: MSH 2.2 has no size_t fields; size_bytes must be 8");
  const Eigen::Index n = mesh.vertices.rows();
  if (mesh.elements.size() > 0 && (mesh.elements.minCoeff() < 0 || mesh.elements.maxCoeff() >= n))
    throw std::invalid_argument("write_msh: element vertex index out of range");
  MshWriter writer(mesh, version, binary, size_bytes);
  detail::write_file_atomic(path, writer.write());
}

}  // namespace dd_opt::mesh
