// Gmsh MSH reader: versions 2.2, 4.0 and 4.1, ASCII and binary.

#include "io_util.hpp"

#include <dd_opt/mesh/msh.hpp>

#include <algorithm>
#include <map>
#include <unordered_map>

namespace dd_opt::mesh {

namespace {

using detail::Cursor;
using detail::quote;

enum class Version { v2, v40, v41 };

class MshReader {
 public:
  MshReader(const std::string& path, std::string_view data, int dim)
      : c_(path, data), dim_(dim), want_type_(dim == 3 ? 4 : 2), want_nodes_(dim + 1) {}

  SimplexMesh read(const ReadOptions& options);

 private:
  // ---- header and sections ----
  void read_header();
  void read_sections();
  void skip_section(const std::string& name, std::uint64_t start);

  // ---- shared helpers ----
  /// Before record i of n: skips blank lines and rejects the end of the file or a `$` line.
  void before_record(std::uint64_t i, std::uint64_t n, const char* what) {
    c_.skip_blank_lines();
    if (c_.eof())
      c_.fail("file ends after " + std::to_string(i) + " of the " + std::to_string(n) + " " + what +
                  " announced",
              std::to_string(n) + " " + what);
    if (*c_.ptr() == '$')
      c_.fail("section ends after " + std::to_string(i) + " of the " + std::to_string(n) + " " + what +
                  " announced",
              std::to_string(n) + " " + what + ", as the count says");
  }
  void end_section(const char* marker, const char* after) {
    c_.skip_blank_lines();
    c_.expect_line(marker, after);
  }
  /// n records of `record_bytes` each must fit in the rest of the binary data.
  void require_records(std::uint64_t n, std::uint64_t record_bytes, const char* what) {
    if (record_bytes != 0 && n > c_.remaining() / record_bytes)
      c_.fail("file ends in the middle of " + std::string(what) + " (" + std::to_string(n) + " records of " +
                  std::to_string(record_bytes) + " bytes announced, " + std::to_string(c_.remaining()) +
                  " bytes left)",
              std::to_string(n) + " complete records");
  }
  std::uint64_t bin_size(const char* what) { return c_.read_binary_size(size_bytes_, what); }
  int bin_int(const char* what) { return c_.read_binary<std::int32_t>(what); }
  std::uint64_t bin_node_tag(std::int64_t v) {
    if (v <= 0) c_.fail("node tag " + std::to_string(v), "a positive node tag");
    return static_cast<std::uint64_t>(v);
  }
  void reserve_nodes(std::uint64_t n) {
    const std::uint64_t cap = std::min<std::uint64_t>(n, c_.remaining() / 4 + 1);
    node_tags_.reserve(node_tags_.size() + cap);
    node_pos_.reserve(node_pos_.size() + cap);
    xyz_.reserve(xyz_.size() + 3 * cap);
  }
  void add_node(std::uint64_t tag, std::uint64_t pos, double x, double y, double z) {
    node_tags_.push_back(tag);
    node_pos_.push_back(pos);
    xyz_.push_back(x);
    xyz_.push_back(y);
    xyz_.push_back(z);
  }
  void check_entity_dim(int d) {
    if (d < 0 || d > 3) c_.fail("entity dimension " + std::to_string(d), "0, 1, 2 or 3");
  }
  void check_parametric(int p) {
    if (p != 0 && p != 1) c_.fail("parametric flag " + std::to_string(p), "0 or 1");
  }
  int known_type_nodes(int type) {
    const int k = msh_element_node_count(type);
    if (k < 0)
      c_.fail("element type " + std::to_string(type) + " has no fixed node count known to this reader",
              "a fixed-size gmsh element type (needed to skip it in binary data)");
    return k;
  }
  void count_other(int type, std::uint64_t n) {
    if (n > 0) other_types_[type] += n;
  }

  // ---- MSH 4: what the text and binary forms of $Nodes and $Elements share ----
  // `item` is "node" or "element", `section` "$Nodes" or "$Elements".
  struct V4SectionHead {
    std::uint64_t blocks;
    std::uint64_t items;
  };
  /// The section's head: the block count and the item count (4.1 adds the tag range, read and
  /// unused); a text head ends its line.
  V4SectionHead v4_section_head(const std::string& item, const char* section) {
    const std::string head = std::string("the ") + section + " header";
    auto size = [&](const std::string& what) {
      return binary_ ? bin_size(head.c_str()) : c_.read_int<std::uint64_t>(what.c_str());
    };
    V4SectionHead h;
    h.blocks = size("the number of " + item + " blocks");
    h.items = size("the number of " + item + "s");
    if (version_ == Version::v41) {
      (void)size("the minimum " + item + " tag");
      (void)size("the maximum " + item + " tag");
    }
    if (!binary_) c_.expect_eol(head.c_str());
    return h;
  }
  /// A block head's entity dimension (checked) and entity tag, in the version's order (4.1:
  /// dimension first). `binary_what` names the block head in binary errors.
  int v4_block_entity_dim(const char* binary_what) {
    auto read = [&](const char* what) { return binary_ ? bin_int(binary_what) : c_.read_int<int>(what); };
    int edim;
    if (version_ == Version::v41) {
      edim = read("the entity dimension");
      check_entity_dim(edim);
      (void)read("the entity tag");
    } else {
      (void)read("the entity tag");
      edim = read("the entity dimension");
      check_entity_dim(edim);
    }
    return edim;
  }
  /// A block of `count` items (its head at `header`) must fit in the `n` announced, `total`
  /// read before it.
  void check_v4_block(std::uint64_t header, std::uint64_t count, std::uint64_t n, std::uint64_t total,
                      const std::string& item, const char* section) {
    if (count > n - total)
      throw c_.error_at(header,
                        item + " block of " + std::to_string(count) + " " + item + "s exceeds the " + std::to_string(n) +
                            " " + item + "s announced in the " + section + " header",
                        "blocks adding up to the " + item + " count");
  }
  /// After the last block: the blocks hold the `n` items announced, and `end_marker` follows.
  void end_v4_section(std::uint64_t total, std::uint64_t n, const std::string& item, const char* section,
                      const char* end_marker) {
    if (total != n)
      c_.fail("the " + item + " blocks hold " + std::to_string(total) + " " + item + "s, the " + section +
                  " header announces " + std::to_string(n),
              "blocks adding up to the " + item + " count");
    end_section(end_marker, ("after the last " + item + " block announced").c_str());
  }

  // ---- text element line: nodes after the tag (and, for 2.2, the type and tags) ----
  void read_element_nodes_text(int type, std::uint64_t pos);

  // ---- sections ----
  void nodes_v2();
  void elements_v2();
  void entities_v4();
  void nodes_v4_text();
  void nodes_v4_binary();
  void elements_v4_text();
  void elements_v4_binary();

  Cursor c_;
  int dim_;
  int want_type_;
  int want_nodes_;
  Version version_ = Version::v41;
  bool binary_ = false;
  int size_bytes_ = 8;
  bool have_nodes_ = false;
  bool have_elements_ = false;
  bool have_entities_ = false;

  std::vector<std::uint64_t> node_tags_;
  std::vector<std::uint64_t> node_pos_;
  std::vector<double> xyz_;
  std::vector<std::uint64_t> elem_tags_;  // want_nodes_ node tags per selected element
  std::vector<std::uint64_t> elem_pos_;
  std::map<int, std::uint64_t> other_types_;
};

void MshReader::read_header() {
  c_.skip_blank_lines();
  if (!c_.line_is("$MeshFormat"))
    c_.fail("not a gmsh MSH file: found " + quote(c_.peek_token()), "$MeshFormat on the first line");
  c_.read_line();
  c_.skip_blank_lines();
  const std::uint64_t format_line = c_.position();
  const std::string_view ver = c_.read_token();
  if (ver.empty()) c_.fail("missing MSH version", "'version file-type data-size'");
  if (ver == "2" || ver == "2.0" || ver == "2.1" || ver == "2.2") {
    version_ = Version::v2;
  } else if (ver == "4" || ver == "4.0") {
    version_ = Version::v40;
  } else if (ver == "4.1") {
    version_ = Version::v41;
  } else {
    c_.fail("unsupported MSH version " + quote(ver), "2.2, 4.0 or 4.1");
  }
  const int file_type = c_.read_int<int>("file-type (0 = ASCII, 1 = binary)");
  if (file_type != 0 && file_type != 1) c_.fail("file-type " + std::to_string(file_type), "0 (ASCII) or 1 (binary)");
  const int data_size = c_.read_int<int>("data-size");
  c_.expect_eol("the data-size");
  binary_ = file_type == 1;
  if (binary_) {
    if (version_ == Version::v2) {
      if (data_size != 8)
        throw c_.error_at(format_line, "data-size " + std::to_string(data_size),
                          "8 (the size of a double) for binary MSH 2.2");
    } else {
      if (data_size != 4 && data_size != 8)
        throw c_.error_at(format_line, "data-size " + std::to_string(data_size),
                          "4 or 8 (the size of size_t) for binary MSH 4");
      size_bytes_ = data_size;
    }
    c_.use_byte_positions(true);
    const std::uint64_t at = c_.position();
    const std::uint32_t one = c_.read_binary<std::uint32_t>("the endianness marker");
    if (one == 0x01000000u) {
      c_.set_swap_bytes(true);
    } else if (one != 1u) {
      throw c_.error_at(at, "endianness marker reads " + std::to_string(one), "the int 1 after the format line");
    }
    c_.expect_eol("the endianness marker");
  }
  end_section("$EndMeshFormat", "after the format line");
}

void MshReader::skip_section(const std::string& name, std::uint64_t start) {
  const std::string marker = "$End" + name;
  if (!c_.skip_past_marker_line(marker))
    throw c_.error_at(start, "section $" + name + " is never closed", marker);
}

void MshReader::read_sections() {
  for (;;) {
    c_.skip_blank_lines();
    if (c_.eof()) break;
    const std::uint64_t start = c_.position();
    if (*c_.ptr() != '$') c_.fail("unexpected " + quote(c_.peek_token()) + " between sections", "a $Section line");
    const std::string_view head = c_.read_line();
    std::string name(head.substr(1));
    if (const auto sp = name.find_first_of(" \t"); sp != std::string::npos) name.resize(sp);
    if (name.rfind("End", 0) == 0)
      throw c_.error_at(start, "stray " + quote(head), "a $Section line");
    if (name == "Nodes") {
      if (have_nodes_) throw c_.error_at(start, "second $Nodes section", "a single $Nodes section");
      have_nodes_ = true;
      if (version_ == Version::v2) nodes_v2();
      else if (binary_) nodes_v4_binary();
      else nodes_v4_text();
    } else if (name == "Elements") {
      if (have_elements_) throw c_.error_at(start, "second $Elements section", "a single $Elements section");
      have_elements_ = true;
      if (version_ == Version::v2) elements_v2();
      else if (binary_) elements_v4_binary();
      else elements_v4_text();
    } else if (name == "Entities" && version_ != Version::v2) {
      if (have_entities_) throw c_.error_at(start, "second $Entities section", "a single $Entities section");
      have_entities_ = true;
      entities_v4();
    } else {
      skip_section(name, start);  // $PhysicalNames, $PartitionedEntities, $Periodic, $NodeData, ...
    }
  }
  if (!have_nodes_) throw MeshError::in_file(c_.path(), "no $Nodes section", "a $Nodes section");
  if (!have_elements_) throw MeshError::in_file(c_.path(), "no $Elements section", "an $Elements section");
}

// ---------------------------------------------------------------------------------------------
// MSH 2.2

void MshReader::nodes_v2() {
  c_.skip_blank_lines();
  const auto n = c_.read_int<std::uint64_t>("the node count");
  c_.expect_eol("the node count");
  if (!binary_) {
    reserve_nodes(n);
    for (std::uint64_t i = 0; i < n; ++i) {
      before_record(i, n, "nodes");
      const std::uint64_t pos = c_.position();
      const auto tag = c_.read_int<std::uint64_t>("node tag");
      const double x = c_.read_coordinate("x coordinate");
      const double y = c_.read_coordinate("y coordinate");
      const double z = c_.read_coordinate("z coordinate");
      c_.expect_eol("the node coordinates");
      if (tag == 0) throw c_.error_at(pos, "node tag 0", "a positive node tag");
      add_node(tag, pos, x, y, z);
    }
  } else {
    require_records(n, 4 + 3 * 8, "the nodes");
    reserve_nodes(n);
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint64_t pos = c_.position();
      const std::uint64_t tag = bin_node_tag(bin_int("node tag"));
      double x[3];
      for (double& v : x) {
        v = c_.read_binary<double>("node coordinates");
        if (!std::isfinite(v)) throw c_.error_at(pos, "node has a non-finite coordinate", "finite coordinates");
      }
      add_node(tag, pos, x[0], x[1], x[2]);
    }
  }
  end_section("$EndNodes", ("after the last of the " + std::to_string(n) + " nodes announced").c_str());
}

void MshReader::read_element_nodes_text(int type, std::uint64_t pos) {
  const int k = msh_element_node_count(type);
  if (type == want_type_) {
    for (int j = 0; j < want_nodes_; ++j) elem_tags_.push_back(c_.read_int<std::uint64_t>("an element node tag"));
    elem_pos_.push_back(pos);
    c_.expect_eol(type == 4 ? "the 4 nodes of a tetrahedron (type 4)" : "the 3 nodes of a triangle (type 2)");
  } else if (k >= 0) {
    for (int j = 0; j < k; ++j) (void)c_.read_int<std::uint64_t>("an element node tag");
    c_.expect_eol(("the " + std::to_string(k) + " nodes of element type " + std::to_string(type)).c_str());
    count_other(type, 1);
  } else {
    c_.next_line();  // unknown type: one element per line in ASCII files
    count_other(type, 1);
  }
}

void MshReader::elements_v2() {
  c_.skip_blank_lines();
  const auto n = c_.read_int<std::uint64_t>("the element count");
  c_.expect_eol("the element count");
  if (!binary_) {
    const std::uint64_t cap = std::min<std::uint64_t>(n, c_.remaining() / 16 + 1);
    elem_tags_.reserve(cap * static_cast<std::uint64_t>(want_nodes_));
    elem_pos_.reserve(cap);
    for (std::uint64_t i = 0; i < n; ++i) {
      before_record(i, n, "elements");
      const std::uint64_t pos = c_.position();
      (void)c_.read_int<std::uint64_t>("element tag");
      const int type = c_.read_int<int>("element type");
      const int ntags = c_.read_int<int>("number of tags");
      if (ntags < 0) c_.fail("negative number of tags " + std::to_string(ntags), "a tag count >= 0");
      for (int t = 0; t < ntags; ++t) (void)c_.read_int<long long>("an element tag (physical, elementary, ...)");
      read_element_nodes_text(type, pos);
    }
  } else {
    std::uint64_t done = 0;
    while (done < n) {
      const std::uint64_t at = c_.position();
      const int type = bin_int("element group header");
      const int follow = bin_int("element group header");
      const int ntags = bin_int("element group header");
      const int k = known_type_nodes(type);
      if (follow < 0 || static_cast<std::uint64_t>(follow) > n - done)
        throw c_.error_at(at, "element group of " + std::to_string(follow) + " elements, but only " +
                                  std::to_string(n - done) + " of the announced " + std::to_string(n) + " remain",
                          "groups adding up to the element count");
      if (ntags < 0) throw c_.error_at(at, "negative number of tags " + std::to_string(ntags), "a tag count >= 0");
      const std::uint64_t rec = 4ull * (1ull + static_cast<std::uint64_t>(ntags) + static_cast<std::uint64_t>(k));
      require_records(static_cast<std::uint64_t>(follow), rec, "the elements");
      if (type == want_type_) {
        for (int e = 0; e < follow; ++e) {
          elem_pos_.push_back(c_.position());
          c_.advance(4ull * (1ull + static_cast<std::uint64_t>(ntags)));
          for (int j = 0; j < k; ++j) elem_tags_.push_back(bin_node_tag(bin_int("element nodes")));
        }
      } else {
        c_.advance(rec * static_cast<std::uint64_t>(follow));
        count_other(type, static_cast<std::uint64_t>(follow));
      }
      done += static_cast<std::uint64_t>(follow);
    }
  }
  end_section("$EndElements", ("after the last of the " + std::to_string(n) + " elements announced").c_str());
}

// ---------------------------------------------------------------------------------------------
// MSH 4.0 / 4.1

void MshReader::entities_v4() {
  const bool v41 = version_ == Version::v41;
  auto read_u = [&](const char* what) {
    return binary_ ? bin_size(what) : c_.read_int<std::uint64_t>(what, true);
  };
  auto read_i = [&](const char* what) { return binary_ ? bin_int(what) : c_.read_int<int>(what, true); };
  auto read_d = [&](const char* what) {
    return binary_ ? c_.read_binary<double>(what) : c_.read_double(what, true);
  };
  std::uint64_t counts[4];
  counts[0] = read_u("the number of points");
  counts[1] = read_u("the number of curves");
  counts[2] = read_u("the number of surfaces");
  counts[3] = read_u("the number of volumes");
  static const char* names[4] = {"point", "curve", "surface", "volume"};
  for (int d = 0; d < 4; ++d) {
    for (std::uint64_t i = 0; i < counts[d]; ++i) {
      if (!binary_) {
        c_.skip_space();
        if (c_.eof() || *c_.ptr() == '$')
          c_.fail("$Entities ends after " + std::to_string(i) + " of the " + std::to_string(counts[d]) + " " +
                      names[d] + " entities announced",
                  std::to_string(counts[d]) + " " + names[d] + " entities");
      }
      (void)read_i("an entity tag");
      // 4.1 points store X Y Z; 4.0 points and all other entities a bounding box.
      const int nd = (d == 0 && v41) ? 3 : 6;
      for (int j = 0; j < nd; ++j) (void)read_d("an entity coordinate / bounding box value");
      const std::uint64_t nphys = read_u("the number of physical tags");
      if (nphys > c_.remaining()) c_.fail("physical tag count " + std::to_string(nphys) + " exceeds the file size");
      for (std::uint64_t j = 0; j < nphys; ++j) (void)read_i("a physical tag");
      if (d > 0) {
        const std::uint64_t nb = read_u("the number of bounding entities");
        if (nb > c_.remaining()) c_.fail("bounding entity count " + std::to_string(nb) + " exceeds the file size");
        for (std::uint64_t j = 0; j < nb; ++j) (void)read_i("a bounding entity tag");
      }
    }
  }
  if (!binary_) c_.expect_eol("the last entity");
  end_section("$EndEntities", "after the last entity announced");
}

void MshReader::nodes_v4_text() {
  const bool v41 = version_ == Version::v41;
  const auto [nblocks, n] = v4_section_head("node", "$Nodes");
  reserve_nodes(n);
  std::uint64_t total = 0;
  for (std::uint64_t b = 0; b < nblocks; ++b) {
    before_record(b, nblocks, "node blocks");
    const std::uint64_t header = c_.position();
    const int edim = v4_block_entity_dim(nullptr);
    const int parametric = c_.read_int<int>("the parametric flag");
    check_parametric(parametric);
    const auto count = c_.read_int<std::uint64_t>("the number of nodes in the block");
    c_.expect_eol("the node block header");
    check_v4_block(header, count, n, total, "node", "$Nodes");
    const int npar = parametric ? edim : 0;
    if (v41) {
      const std::size_t first = node_tags_.size();
      for (std::uint64_t i = 0; i < count; ++i) {
        before_record(i, count, "node tags of the block");
        const std::uint64_t pos = c_.position();
        const auto tag = c_.read_int<std::uint64_t>("a node tag");
        c_.expect_eol("the node tag");
        if (tag == 0) throw c_.error_at(pos, "node tag 0", "a positive node tag");
        add_node(tag, pos, 0, 0, 0);
      }
      for (std::uint64_t i = 0; i < count; ++i) {
        before_record(i, count, "node coordinate lines of the block");
        double* x = &xyz_[3 * (first + i)];
        x[0] = c_.read_coordinate("x coordinate");
        x[1] = c_.read_coordinate("y coordinate");
        x[2] = c_.read_coordinate("z coordinate");
        for (int j = 0; j < npar; ++j) (void)c_.read_double("a parametric coordinate");
        c_.expect_eol(npar ? "the parametric coordinates" : "the node coordinates");
      }
    } else {
      for (std::uint64_t i = 0; i < count; ++i) {
        before_record(i, count, "nodes of the block");
        const std::uint64_t pos = c_.position();
        const auto tag = c_.read_int<std::uint64_t>("a node tag");
        const double x = c_.read_coordinate("x coordinate");
        const double y = c_.read_coordinate("y coordinate");
        const double z = c_.read_coordinate("z coordinate");
        for (int j = 0; j < npar; ++j) (void)c_.read_double("a parametric coordinate");
        c_.expect_eol(npar ? "the parametric coordinates" : "the node coordinates");
        if (tag == 0) throw c_.error_at(pos, "node tag 0", "a positive node tag");
        add_node(tag, pos, x, y, z);
      }
    }
    total += count;
  }
  end_v4_section(total, n, "node", "$Nodes", "$EndNodes");
}

void MshReader::nodes_v4_binary() {
  const bool v41 = version_ == Version::v41;
  const auto [nblocks, n] = v4_section_head("node", "$Nodes");
  reserve_nodes(n);
  std::uint64_t total = 0;
  for (std::uint64_t b = 0; b < nblocks; ++b) {
    const std::uint64_t header = c_.position();
    const int edim = v4_block_entity_dim("a node block header");
    const int parametric = bin_int("a node block header");
    check_parametric(parametric);
    const std::uint64_t count = bin_size("a node block header");
    check_v4_block(header, count, n, total, "node", "$Nodes");
    const int npar = parametric ? edim : 0;
    if (v41) {
      require_records(count, static_cast<std::uint64_t>(size_bytes_) + 8ull * (3 + npar), "a node block");
      const std::size_t first = node_tags_.size();
      for (std::uint64_t i = 0; i < count; ++i) {
        const std::uint64_t pos = c_.position();
        const std::uint64_t tag = bin_size("a node tag");
        if (tag == 0) throw c_.error_at(pos, "node tag 0", "a positive node tag");
        add_node(tag, pos, 0, 0, 0);
      }
      for (std::uint64_t i = 0; i < count; ++i) {
        const std::uint64_t pos = c_.position();
        double* x = &xyz_[3 * (first + i)];
        for (int j = 0; j < 3; ++j) {
          x[j] = c_.read_binary<double>("node coordinates");
          if (!std::isfinite(x[j])) throw c_.error_at(pos, "node has a non-finite coordinate", "finite coordinates");
        }
        c_.advance(8ull * static_cast<std::uint64_t>(npar));
      }
    } else {
      require_records(count, 4ull + 8ull * (3 + npar), "a node block");
      for (std::uint64_t i = 0; i < count; ++i) {
        const std::uint64_t pos = c_.position();
        const std::uint64_t tag = bin_node_tag(bin_int("a node tag"));
        double x[3];
        for (double& v : x) {
          v = c_.read_binary<double>("node coordinates");
          if (!std::isfinite(v)) throw c_.error_at(pos, "node has a non-finite coordinate", "finite coordinates");
        }
        c_.advance(8ull * static_cast<std::uint64_t>(npar));
        add_node(tag, pos, x[0], x[1], x[2]);
      }
    }
    total += count;
  }
  end_v4_section(total, n, "node", "$Nodes", "$EndNodes");
}

void MshReader::elements_v4_text() {
  const auto [nblocks, n] = v4_section_head("element", "$Elements");
  std::uint64_t total = 0;
  for (std::uint64_t b = 0; b < nblocks; ++b) {
    before_record(b, nblocks, "element blocks");
    const std::uint64_t header = c_.position();
    (void)v4_block_entity_dim(nullptr);
    const int type = c_.read_int<int>("the element type");
    const auto count = c_.read_int<std::uint64_t>("the number of elements in the block");
    c_.expect_eol("the element block header");
    check_v4_block(header, count, n, total, "element", "$Elements");
    if (type == want_type_) {
      elem_tags_.reserve(elem_tags_.size() + want_nodes_ * std::min<std::uint64_t>(count, c_.remaining() / 8 + 1));
      elem_pos_.reserve(elem_pos_.size() + std::min<std::uint64_t>(count, c_.remaining() / 8 + 1));
    }
    for (std::uint64_t i = 0; i < count; ++i) {
      before_record(i, count, "elements of the block");
      const std::uint64_t pos = c_.position();
      (void)c_.read_int<std::uint64_t>("an element tag");
      read_element_nodes_text(type, pos);
    }
    total += count;
  }
  end_v4_section(total, n, "element", "$Elements", "$EndElements");
}

void MshReader::elements_v4_binary() {
  const bool v41 = version_ == Version::v41;
  const auto [nblocks, n] = v4_section_head("element", "$Elements");
  const std::uint64_t isize = v41 ? static_cast<std::uint64_t>(size_bytes_) : 4;
  std::uint64_t total = 0;
  for (std::uint64_t b = 0; b < nblocks; ++b) {
    const std::uint64_t header = c_.position();
    (void)v4_block_entity_dim("an element block header");
    const int type = bin_int("an element block header");
    const std::uint64_t count = bin_size("an element block header");
    const int k = known_type_nodes(type);
    check_v4_block(header, count, n, total, "element", "$Elements");
    const std::uint64_t rec = isize * (1ull + static_cast<std::uint64_t>(k));
    require_records(count, rec, "an element block");
    if (type == want_type_) {
      elem_tags_.reserve(elem_tags_.size() + want_nodes_ * count);
      elem_pos_.reserve(elem_pos_.size() + count);
      for (std::uint64_t e = 0; e < count; ++e) {
        elem_pos_.push_back(c_.position());
        c_.advance(isize);
        for (int j = 0; j < k; ++j) {
          const std::uint64_t t = v41 ? bin_size("element nodes") : bin_node_tag(bin_int("element nodes"));
          elem_tags_.push_back(t);
        }
      }
    } else {
      c_.advance(rec * count);
      count_other(type, count);
    }
    total += count;
  }
  end_v4_section(total, n, "element", "$Elements", "$EndElements");
}

// ---------------------------------------------------------------------------------------------

SimplexMesh MshReader::read(const ReadOptions& options) {
  read_header();
  read_sections();
  const std::string& path = c_.path();
  const bool bytes = c_.byte_positions();
  auto err = [&](std::uint64_t pos, std::string msg, std::string expected) {
    return bytes ? MeshError::at_byte(path, pos, std::move(msg), std::move(expected))
                 : MeshError::at_line(path, pos, std::move(msg), std::move(expected));
  };

  const std::size_t n = node_tags_.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    throw MeshError::in_file(path, "too many nodes", "at most 2^31 - 1");
  const std::size_t m = elem_pos_.size();
  if (m == 0) {
    std::string others;
    for (const auto& [type, count] : other_types_)
      others += (others.empty() ? "" : ", ") + std::to_string(count) + " of type " + std::to_string(type);
    throw MeshError::in_file(path,
                             std::string("no ") + (dim_ == 3 ? "tetrahedra (element type 4)" : "triangles (element type 2)") +
                                 " in the file" + (others.empty() ? "" : "; it holds " + others),
                             std::string("at least one element of type ") + std::to_string(want_type_) +
                                 " for dim " + std::to_string(dim_));
  }
  if (m > static_cast<std::size_t>(std::numeric_limits<Index>::max()))
    throw MeshError::in_file(path, "too many elements", "at most 2^31 - 1");

  // Node tag -> 0-based index, in file order.
  const std::uint64_t max_tag = n ? *std::max_element(node_tags_.begin(), node_tags_.end()) : 0;
  const bool dense = max_tag <= 4 * static_cast<std::uint64_t>(n) + 1024;
  std::vector<Index> lut;
  std::unordered_map<std::uint64_t, Index> map;
  if (dense) {
    lut.assign(static_cast<std::size_t>(max_tag) + 1, -1);
  } else {
    map.reserve(n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t tag = node_tags_[i];
    Index& slot = dense ? lut[static_cast<std::size_t>(tag)] : map.try_emplace(tag, -1).first->second;
    if (slot != -1)
      throw err(node_pos_[i], "node tag " + std::to_string(tag) + " is defined twice (first as node " +
                                  std::to_string(slot) + ", 0-based)",
                "unique node tags");
    slot = static_cast<Index>(i);
  }
  auto lookup = [&](std::uint64_t tag) -> Index {
    if (dense) return tag <= max_tag ? lut[static_cast<std::size_t>(tag)] : -1;
    const auto it = map.find(tag);
    return it == map.end() ? -1 : it->second;
  };

  SimplexMesh mesh;
  mesh.dim = dim_;
  mesh.vertices.resize(static_cast<Eigen::Index>(n), dim_);
  for (std::size_t i = 0; i < n; ++i)
    for (int j = 0; j < dim_; ++j) mesh.vertices(static_cast<Eigen::Index>(i), j) = xyz_[3 * i + j];
  mesh.elements.resize(static_cast<Eigen::Index>(m), want_nodes_);
  for (std::size_t e = 0; e < m; ++e) {
    for (int j = 0; j < want_nodes_; ++j) {
      const std::uint64_t tag = elem_tags_[e * want_nodes_ + j];
      const Index v = lookup(tag);
      if (v < 0)
        throw err(elem_pos_[e], "element uses node tag " + std::to_string(tag) + ", which $Nodes does not define",
                  "a node tag listed in $Nodes");
      mesh.elements(static_cast<Eigen::Index>(e), j) = v;
    }
  }
  detail::validate_elements(mesh, options, path, &elem_pos_, bytes);
  return mesh;
}

}  // namespace

SimplexMesh read_msh(const std::filesystem::path& path, int dim, const ReadOptions& options) {
  if (dim != 2 && dim != 3)
    throw MeshError::in_file(path.string(), "read_msh called with dim " + std::to_string(dim), "dim 2 or 3");
  const detail::FileBuffer data = detail::read_file(path);
  MshReader reader(path.string(), data, dim);
  return reader.read(options);
}

}  // namespace dd_opt::mesh
