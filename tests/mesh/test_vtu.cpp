// VTU writer (ASCII and appended raw) and PvdSeries, parsed back with a small XML scanner.

#include "mesh_test_util.hpp"

#include <dd_opt/mesh/msh.hpp>
#include <dd_opt/mesh/vtu.hpp>

#include <cstring>
#include <map>

using namespace dd_opt::mesh;
using mesh_test::TempDir;

namespace {

struct Element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;        // content up to the first child or the closing tag
  std::size_t depth = 0;
};

// A minimal XML scanner for what the writers produce: checks that tags nest and close, and
// returns the elements in document order. Stops at `<AppendedData ...>` (raw bytes follow),
// whose start is returned in `appended_at`.
std::vector<Element> scan_xml(const std::string& s, std::size_t* appended_at = nullptr) {
  std::vector<Element> out;
  std::vector<std::string> stack;
  std::size_t i = 0;
  REQUIRE(s.rfind("<?xml", 0) == 0);
  i = s.find("?>") + 2;
  while (true) {
    const std::size_t lt = s.find('<', i);
    if (lt == std::string::npos) break;
    if (!out.empty() && stack.size() == out.back().depth + 1) out.back().text += s.substr(i, lt - i);
    const std::size_t gt = s.find('>', lt);
    REQUIRE(gt != std::string::npos);
    std::string tag = s.substr(lt + 1, gt - lt - 1);
    i = gt + 1;
    if (tag[0] == '/') {
      REQUIRE_MESSAGE(!stack.empty(), "closing tag without an opening one: " << tag);
      CHECK(stack.back() == tag.substr(1));
      stack.pop_back();
      continue;
    }
    const bool self_closing = tag.back() == '/';
    if (self_closing) tag.pop_back();
    Element e;
    std::size_t p = tag.find_first_of(" \n\t");
    e.name = tag.substr(0, p);
    while (p != std::string::npos) {
      const std::size_t eq = tag.find('=', p);
      if (eq == std::string::npos) break;
      std::size_t k = tag.find_first_not_of(" \n\t", p);
      const std::string key = tag.substr(k, eq - k);
      REQUIRE(tag[eq + 1] == '"');
      const std::size_t close = tag.find('"', eq + 2);
      e.attributes[key] = tag.substr(eq + 2, close - eq - 2);
      p = close + 1;
    }
    e.depth = stack.size();
    out.push_back(e);
    if (e.name == "AppendedData") {
      REQUIRE(appended_at != nullptr);
      *appended_at = i;
      return out;
    }
    if (!self_closing) stack.push_back(e.name);
  }
  CHECK_MESSAGE(stack.empty(), "unclosed tags, innermost " << (stack.empty() ? "" : stack.back()));
  return out;
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> v;
  std::istringstream s(text);
  double x;
  while (s >> x) v.push_back(x);
  return v;
}

std::size_t type_size(const std::string& t) {
  if (t == "Float64" || t == "Int64" || t == "UInt64") return 8;
  if (t == "Int32" || t == "Float32") return 4;
  if (t == "UInt8") return 1;
  FAIL("unexpected VTK type " << t);
  return 0;
}

const Element& find(const std::vector<Element>& els, const std::string& name) {
  for (const auto& e : els)
    if (e.attributes.count("Name") && e.attributes.at("Name") == name) return e;
  FAIL("no DataArray named " << name);
  static Element none;
  return none;
}

}  // namespace

TEST_CASE("vtu ASCII: tets with point scalars, vectors and int / double cell data") {
  TempDir tmp;
  const SimplexMesh m = read_msh(mesh_test::project_data_dir() / "bunny5K.msh", 3);
  const Eigen::Index n = m.vertices.rows(), e = m.elements.rows();
  Eigen::VectorXi part(e);
  for (Eigen::Index i = 0; i < e; ++i) part(i) = static_cast<int>(i % 7);
  VtuData pd, cd;
  pd.add_scalar("height", m.vertices.col(2)).add_vector("displacement", m.vertices * 0.5);
  cd.add_int("subdomain", part).add_scalar("volume", Eigen::VectorXd::Constant(e, 0.25));
  const auto path = tmp / "bunny.vtu";
  write_vtu(path, m.vertices, m.elements, pd, cd);
  CHECK_FALSE(std::filesystem::exists(tmp / "bunny.vtu.tmp"));

  const std::string text = mesh_test::read_text(path);
  const auto els = scan_xml(text);
  REQUIRE(els.size() >= 3);
  CHECK(els[0].name == "VTKFile");
  CHECK(els[0].attributes.at("type") == "UnstructuredGrid");
  const Element* piece = nullptr;
  for (const auto& x : els)
    if (x.name == "Piece") piece = &x;
  REQUIRE(piece != nullptr);
  CHECK(piece->attributes.at("NumberOfPoints") == std::to_string(n));
  CHECK(piece->attributes.at("NumberOfCells") == std::to_string(e));

  const auto points = numbers(find(els, "Points").text);
  REQUIRE(points.size() == static_cast<std::size_t>(3 * n));
  for (Eigen::Index i = 0; i < n; ++i)
    for (int j = 0; j < 3; ++j) CHECK(points[static_cast<std::size_t>(3 * i + j)] == m.vertices(i, j));
  const auto conn = numbers(find(els, "connectivity").text);
  REQUIRE(conn.size() == static_cast<std::size_t>(4 * e));
  CHECK(conn[4 * 5 + 2] == m.elements(5, 2));
  const auto offsets = numbers(find(els, "offsets").text);
  REQUIRE(offsets.size() == static_cast<std::size_t>(e));
  CHECK(offsets.back() == 4.0 * static_cast<double>(e));
  const auto types = numbers(find(els, "types").text);
  REQUIRE(types.size() == static_cast<std::size_t>(e));
  CHECK(std::all_of(types.begin(), types.end(), [](double t) { return t == 10; }));
  CHECK(numbers(find(els, "height").text).size() == static_cast<std::size_t>(n));
  const Element& disp = find(els, "displacement");
  CHECK(disp.attributes.at("NumberOfComponents") == "3");
  CHECK(numbers(disp.text).size() == static_cast<std::size_t>(3 * n));
  const Element& sub = find(els, "subdomain");
  CHECK(sub.attributes.at("type") == "Int32");
  const auto subv = numbers(sub.text);
  REQUIRE(subv.size() == static_cast<std::size_t>(e));
  CHECK(subv[13] == 6);
  CHECK(find(els, "volume").attributes.at("type") == "Float64");

  CHECK_THROWS_AS(write_vtu(path, m.vertices, m.elements, VtuData().add_scalar("bad", Eigen::VectorXd::Zero(3))),
                  std::invalid_argument);
}

TEST_CASE("vtu appended raw: 2D triangles, byte counts and offsets are consistent") {
  TempDir tmp;
  Eigen::MatrixXd v(4, 2);
  v << 0, 0, 1, 0, 0, 1, 1, 1;
  Eigen::MatrixXi f(2, 3);
  f << 0, 1, 2, 1, 3, 2;
  VtuData pd, cd;
  pd.add_vector("uv", v).add_scalar("s", Eigen::VectorXd::LinSpaced(4, 0, 1));
  cd.add_int("id", Eigen::Vector2i(3, 4));
  const auto path = tmp / "tri.vtu";
  write_vtu(path, v, f, pd, cd, VtuEncoding::appended_raw);
  const std::string data = mesh_test::read_text(path);
  std::size_t at = 0;
  const auto els = scan_xml(data, &at);
  const Element& root = els[0];
  CHECK(root.attributes.at("header_type") == "UInt64");
  const std::size_t us = data.find('_', at);
  REQUIRE(us != std::string::npos);
  const std::size_t start = us + 1;
  const std::string tail = "\n  </AppendedData>\n</VTKFile>\n";
  REQUIRE(data.size() > start + tail.size());
  CHECK(data.substr(data.size() - tail.size()) == tail);
  const std::size_t blob = data.size() - tail.size() - start;

  std::size_t expected_end = 0;
  int arrays = 0;
  for (const auto& e : els) {
    if (e.name != "DataArray") continue;
    ++arrays;
    CHECK(e.attributes.at("format") == "appended");
    const std::size_t off = std::stoul(e.attributes.at("offset"));
    CHECK(off == expected_end);  // arrays are stored back to back
    std::uint64_t bytes = 0;
    std::memcpy(&bytes, data.data() + start + off, 8);
    const std::size_t comps = e.attributes.count("NumberOfComponents") ? std::stoul(e.attributes.at("NumberOfComponents")) : 1;
    const std::string name = e.attributes.at("Name");
    const bool cell = name == "id" || name == "connectivity" || name == "offsets" || name == "types";
    const std::size_t rows = cell ? 2 : 4;
    CHECK(bytes == rows * comps * type_size(e.attributes.at("type")));
    expected_end = off + 8 + bytes;
    if (name == "connectivity") {
      std::int64_t c[6];
      std::memcpy(c, data.data() + start + off + 8, sizeof c);
      CHECK(c[3] == 1);
      CHECK(c[4] == 3);
    }
    if (name == "Points") {
      double p[12];
      std::memcpy(p, data.data() + start + off + 8, sizeof p);
      CHECK(p[3] == 1.0);
      CHECK(p[11] == 0.0);  // z padded
    }
  }
  CHECK(arrays == 7);
  CHECK(expected_end == blob);
}

TEST_CASE("pvd: atomic rewrite on each add, resume continues an existing series") {
  TempDir tmp;
  const auto pvd = tmp / "run.pvd";
  {
    PvdSeries s(pvd);
    CHECK(std::filesystem::exists(pvd));
    s.add(0.0, "frames/f_0000.vtu");
    s.add(0.1, "frames/f_0001.vtu");
    s.add(0.30000000000000004, "frames/a&b \"q\".vtu");  // escaped in XML, exact time kept
    CHECK_FALSE(std::filesystem::exists(tmp / "run.pvd.tmp"));
    const auto els = scan_xml(mesh_test::read_text(pvd));
    CHECK(els[0].attributes.at("type") == "Collection");
    int datasets = 0;
    for (const auto& e : els) datasets += e.name == "DataSet";
    CHECK(datasets == 3);
  }
  {
    PvdSeries s(pvd, true);  // resume
    REQUIRE(s.entries().size() == 3);
    CHECK(s.entries()[1].time == 0.1);
    CHECK(s.entries()[2].time == 0.30000000000000004);
    CHECK(s.entries()[2].file == "frames/a&b \"q\".vtu");
    s.drop_after(0.1);  // resuming from the checkpoint at t = 0.1
    CHECK(s.entries().size() == 2);
    s.add(0.2, "frames/f_0002.vtu");
  }
  {
    PvdSeries s(pvd, true);
    REQUIRE(s.entries().size() == 3);
    CHECK(s.entries()[2].file == "frames/f_0002.vtu");
  }
  {
    PvdSeries s(pvd);  // not resuming: starts over
    CHECK(s.entries().empty());
    PvdSeries again(pvd, true);
    CHECK(again.entries().empty());
  }
  {
    PvdSeries fresh(tmp / "new.pvd", true);  // resume without a file: empty series
    CHECK(fresh.entries().empty());
    CHECK(std::filesystem::exists(tmp / "new.pvd"));
  }
  const auto bad = mesh_test::write_file(tmp / "bad.pvd", mesh_test::join_lines({
      "<?xml version=\"1.0\"?>", "<VTKFile type=\"Collection\" version=\"0.1\">", "  <Collection>",
      "    <DataSet timestep=\"0\" file=\"a.vtu\"/>", "    <DataSet timestep=\"zero\" file=\"b.vtu\"/>",
      "  </Collection>", "</VTKFile>"}));
  mesh_test::check_line_error(mesh_test::mesh_error_of([&] { PvdSeries s(bad, true); }), bad, 5,
                              "timestep 'zero' is not a number");
  const auto notpvd = mesh_test::write_file(tmp / "x.pvd", "hello\n");
  CHECK(mesh_test::mesh_error_of([&] { PvdSeries s(notpvd, true); }).find("x.pvd: not a ParaView collection") !=
        std::string::npos);
}
