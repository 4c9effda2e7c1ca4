#include "dd_opt/elastodynamics/dot_script.hpp"

#include "dd_opt/elastodynamics/animation.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

namespace dd_opt::elastodynamics {

namespace {

/// The original's `timeStepper` names and our methods (each one of methods(), scene.hpp; a test
/// checks it). ADMMPD, not a method of the original (which then silently runs Newton), is its
/// misspelt ADMM.
struct DotStepper {
  std::string_view original;
  std::string_view method;
};
constexpr DotStepper kDotSteppers[] = {
    {"Newton", "pn"},     {"ADMM", "admm-pd"},    {"ADMMDD", "admm-dd"}, {"LBFGS", "lbfgs-pd"}, {"LBFGSH", "lbfgs-h"},
    {"LBFGSHI", "lbfgs-hi"}, {"LBFGSJH", "lbfgs-jh"}, {"DOT", "dot"},     {"GSDD", "gsdd"},     {"ADMMPD", "admm-pd"},
};

/// The original's names for the unknown-timeStepper message (ADMMPD left out: not the original's).
std::string dot_stepper_list() {
  std::string out;
  for (const DotStepper& d : kDotSteppers)
    if (d.original != "ADMMPD") out += (out.empty() ? "" : ", ") + std::string(d.original);
  return out;
}

struct Line {
  int number = 0;                   // 1-based
  std::vector<std::string> tokens;  // whitespace-separated
};

std::vector<Line> split_lines(std::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view raw = text.substr(pos, end - pos);
    ++number;
    Line line;
    line.number = number;
    std::size_t i = 0;
    while (i < raw.size()) {
      while (i < raw.size() && std::isspace(static_cast<unsigned char>(raw[i]))) ++i;
      std::size_t j = i;
      while (j < raw.size() && !std::isspace(static_cast<unsigned char>(raw[j]))) ++j;
      if (j > i) line.tokens.emplace_back(raw.substr(i, j - i));
      i = j;
    }
    if (!line.tokens.empty() && line.tokens[0][0] != '#') lines.push_back(std::move(line));
    if (end == text.size()) break;
    pos = end + 1;
  }
  return lines;
}

std::optional<double> to_double(const std::string& s) {
  double v = 0.0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> to_integer(const std::string& s) {
  long long v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

class Importer {
 public:
  Importer(std::string_view source, const std::filesystem::path& mesh_dir, std::vector<std::string>* warnings)
      : source_(source), mesh_dir_(mesh_dir), warnings_(warnings) {}

  Scene run(std::string_view text);

 private:
  /// "source:line: message" (no line part for line 0).
  std::string located(int line, const std::string& message) const {
    std::string out = source_;
    if (line > 0) {
      out += ':';
      out += std::to_string(line);
    }
    out += ": ";
    out += message;
    return out;
  }
  [[noreturn]] void fail(int line, const std::string& message) const { throw SceneError(located(line, message)); }
  void warn(int line, const std::string& message) const {
    if (warnings_) warnings_->push_back(located(line, message));
  }
  void arity(const Line& l, std::size_t min_values, std::size_t max_values) const {
    const std::size_t k = l.tokens.size() - 1;
    if (k < min_values || k > max_values) {
      std::string expect = min_values == max_values ? std::to_string(min_values)
                                                    : std::to_string(min_values) + " to " + std::to_string(max_values);
      fail(l.number, "\"" + l.tokens[0] + "\" expects " + expect + " value(s), got " + std::to_string(k));
    }
  }
  double real(const Line& l, std::size_t i) const {
    auto v = to_double(l.tokens[i]);
    if (!v) fail(l.number, "\"" + l.tokens[0] + "\": \"" + l.tokens[i] + "\" is not a number");
    return *v;
  }
  long long integer(const Line& l, std::size_t i) const {
    auto v = to_integer(l.tokens[i]);
    if (!v) fail(l.number, "\"" + l.tokens[0] + "\": \"" + l.tokens[i] + "\" is not an integer");
    return *v;
  }
  /// `key N v1 … vN`, the values possibly continuing on the following lines. Advances `li` past
  /// the lines consumed.
  std::vector<double> number_list(const std::vector<Line>& lines, std::size_t& li) const;
  void time_stepper(const Line& l, Scene& s);

  std::string source_;
  std::filesystem::path mesh_dir_;
  std::vector<std::string>* warnings_;
};

std::vector<double> Importer::number_list(const std::vector<Line>& lines, std::size_t& li) const {
  const Line& head = lines[li];
  if (head.tokens.size() < 2) fail(head.number, "\"" + head.tokens[0] + "\" expects a count N and N numbers");
  const long long count = integer(head, 1);
  if (count < 0) fail(head.number, "\"" + head.tokens[0] + "\": the count must be >= 0, got " + std::to_string(count));
  std::vector<double> values;
  std::size_t ti = 2;
  const Line* cur = &head;
  while (static_cast<long long>(values.size()) < count) {
    if (ti >= cur->tokens.size()) {
      if (li + 1 >= lines.size())
        fail(head.number, "\"" + head.tokens[0] + "\" expects " + std::to_string(count) + " numbers, the file ends after " +
                              std::to_string(values.size()));
      cur = &lines[++li];
      ti = 0;
      continue;
    }
    auto v = to_double(cur->tokens[ti]);
    if (!v)
      fail(cur->number, "\"" + head.tokens[0] + "\" (line " + std::to_string(head.number) + ") expects " +
                            std::to_string(count) + " numbers, got \"" + cur->tokens[ti] + "\" after " +
                            std::to_string(values.size()));
    values.push_back(*v);
    ++ti;
  }
  if (ti < cur->tokens.size())
    fail(cur->number, "unexpected \"" + cur->tokens[ti] + "\" after the " + std::to_string(count) + " values of \"" +
                          head.tokens[0] + "\"");
  return values;
}

void Importer::time_stepper(const Line& l, Scene& s) {
  arity(l, 1, 3);
  const std::string& name = l.tokens[1];
  const std::string_view method = method_from_dot_stepper(name);
  if (method.empty())
    fail(l.number, "unknown timeStepper \"" + name + "\" (known: " + dot_stepper_list() +
                       "; the original silently ran Newton)");
  s.solver = SolverSettings{};
  s.solver.method = std::string(method);
  const bool dd = method_uses_subdomains(method);
  const bool admm_pd = method == "admm-pd";
  // The original caps ADMM-DD at 1000 ADMM iterations per time step.
  if (method == "admm-dd") s.solver.max_iterations = 1000;
  if (!dd && !admm_pd) {
    if (l.tokens.size() > 2) fail(l.number, "timeStepper " + name + " takes no values");
    return;
  }
  if (admm_pd) {
    if (name == "ADMMPD")
      warn(l.number, "\"ADMMPD\" is not a method of the original, which silently ran projected Newton for "
                     "this misspelling of ADMM; imported as the intended ADMM-PD (\"admm-pd\")");
    if (l.tokens.size() > 3) fail(l.number, "timeStepper " + name + " takes one value (iterations)");
    s.solver.max_iterations = 1000;
    if (l.tokens.size() >= 3) {
      const long long it = integer(l, 2);
      if (it < 1) {
        warn(l.number, "ADMM iteration count " + std::to_string(it) + " < 1 becomes 10, as in the original");
        s.solver.max_iterations = 10;
      } else {
        s.solver.max_iterations = static_cast<int>(std::min<long long>(it, 1000000000));
      }
    }
    return;
  }
  // Decomposition methods: `<n>` or `-1 <nodes per subdomain>`.
  if (l.tokens.size() < 3) {
    warn(l.number, "timeStepper " + name + " without a subdomain count: " + std::to_string(kDefaultSubdomains) +
                       " subdomains, as in the original");
    s.solver.subdomains = kDefaultSubdomains;
    return;
  }
  const long long n = integer(l, 2);
  if (n == -1) {
    if (l.tokens.size() != 4) fail(l.number, "timeStepper " + name + " -1 expects the number of nodes per subdomain");
    const long long b = integer(l, 3);
    if (b < 1) fail(l.number, "timeStepper " + name + " -1: nodes per subdomain must be >= 1, got " + std::to_string(b));
    s.solver.nodes_per_subdomain = static_cast<int>(std::min<long long>(b, 1000000000));
    return;
  }
  if (l.tokens.size() > 3) fail(l.number, "timeStepper " + name + " takes one value (subdomains) or -1 <nodes>");
  if (n < -1) fail(l.number, "timeStepper " + name + ": invalid subdomain count " + std::to_string(n));
  if (n < 2) {
    warn(l.number, "timeStepper " + name + " " + std::to_string(n) + ": a count below 2 becomes " +
                       std::to_string(kDefaultSubdomains) + " subdomains, as in the original");
    s.solver.subdomains = kDefaultSubdomains;
    return;
  }
  s.solver.subdomains = static_cast<int>(std::min<long long>(n, 1000000000));
}

Scene Importer::run(std::string_view text) {
  const auto lines = split_lines(text);

  Scene s;
  // The original's defaults, where they differ from ours.
  s.name = std::filesystem::path(source_).stem().string();
  s.material.model = MaterialModel::kSNH;
  s.material.snh_parametrization = SnhParametrization::kOriginal;
  s.material.young = 100.0;
  s.material.poisson = 0.4;
  s.material.density = 1.0;
  s.time.dt = 0.025;
  s.time.frames = 400;
  s.solver.method = "pn";
  s.script.name = "null";
  s.script.handle_ratio = 0.01;
  s.size = 1.0;

  bool have_energy = false, have_stepper = false, have_script = false;
  int resolution = 100;
  enum class Shape { kGrid, kInput } shape = Shape::kGrid;
  std::string mesh_path;
  int shape_line = 0;

  for (std::size_t li = 0; li < lines.size(); ++li) {
    const Line& l = lines[li];
    const std::string& key = l.tokens[0];
    if (key == "energy") {
      arity(l, 1, 1);
      if (l.tokens[1] == "FCR") s.material.model = MaterialModel::kFCR;
      else if (l.tokens[1] == "SNH") s.material.model = MaterialModel::kSNH;
      else fail(l.number, "unknown energy \"" + l.tokens[1] + "\" (FCR or SNH; the original silently used SNH)");
      have_energy = true;
    } else if (key == "timeIntegration") {
      arity(l, 1, 1);
      if (l.tokens[1] != "BE") fail(l.number, "timeIntegration \"" + l.tokens[1] + "\": only BE is supported");
    } else if (key == "timeStepper") {
      time_stepper(l, s);
      have_stepper = true;
    } else if (key == "inexactSolve") {
      arity(l, 1, 1);
      if (integer(l, 1) != 0) warn(l.number, "inexactSolve (ADMM-DD local tolerance) is ignored");
    } else if (key == "warmStart") {
      arity(l, 1, 1);
      const long long w = integer(l, 1);
      const auto warm = warm_start_from_original(w);  // the original's integers, onto WarmStart
      if (!warm) fail(l.number, "warmStart must be in 0..5, got " + std::to_string(w));
      s.warm_start = *warm;
    } else if (key == "resolution") {
      arity(l, 1, 1);
      const long long r = integer(l, 1);
      if (r < 2 || r > 100000000) fail(l.number, "resolution must be in 2..1e8, got " + std::to_string(r));
      resolution = static_cast<int>(r);
    } else if (key == "size") {
      arity(l, 1, 1);
      s.size = real(l, 1);
    } else if (key == "time") {
      arity(l, 2, 2);
      const double duration = real(l, 1), dt = real(l, 2);
      if (!(dt > 0.0)) fail(l.number, "time: dt must be > 0, got " + l.tokens[2]);
      if (!(duration > 0.0)) fail(l.number, "time: duration must be > 0, got " + l.tokens[1]);
      if (!(duration / dt <= static_cast<double>(std::numeric_limits<int>::max())))
        fail(l.number, "time: duration " + l.tokens[1] + " / dt " + l.tokens[2] + " is more than " +
                           std::to_string(std::numeric_limits<int>::max()) + " frames");
      s.time.dt = dt;
      s.time.frames = frames_from_duration(duration, dt);
      if (s.time.frames < 1) fail(l.number, "time: duration shorter than one time step");
    } else if (key == "density") {
      arity(l, 1, 1);
      s.material.density = real(l, 1);
    } else if (key == "stiffness") {
      arity(l, 2, 2);
      s.material.young = real(l, 1);
      s.material.poisson = real(l, 2);
    } else if (key == "turnOffGravity") {
      arity(l, 0, 0);
      s.gravity.enabled = false;
    } else if (key == "script") {
      arity(l, 1, 1);
      if (!parse_script_kind(l.tokens[1])) fail(l.number, "unknown script \"" + l.tokens[1] + "\"");
      s.script.name = l.tokens[1];
      have_script = true;
    } else if (key == "handleRatio") {
      arity(l, 1, 1);
      s.script.handle_ratio = real(l, 1);
    } else if (key == "shape") {
      arity(l, 1, 2);
      shape_line = l.number;
      if (l.tokens[1] == "input") {
        if (l.tokens.size() != 3) fail(l.number, "shape input expects a mesh path");
        shape = Shape::kInput;
        mesh_path = l.tokens[2];
      } else if (l.tokens[1] == "grid") {
        arity(l, 1, 1);
        shape = Shape::kGrid;
        mesh_path.clear();
      } else if (l.tokens[1] == "square" || l.tokens[1] == "rectangle" || l.tokens[1] == "spikes" ||
                 l.tokens[1] == "Sharkey" || l.tokens[1] == "cylinder") {
        fail(l.number, "shape \"" + l.tokens[1] + "\": only the grid primitive and input meshes are supported");
      } else {
        fail(l.number, "unknown shape \"" + l.tokens[1] + "\"");
      }
    } else if (key == "rotateModel") {
      arity(l, 4, 4);
      Rotation r;
      r.axis = {real(l, 1), real(l, 2), real(l, 3)};
      r.degrees = real(l, 4);
      s.rotation = r;
    } else if (key == "tol") {
      const int head_line = l.number;
      const auto values = number_list(lines, li);
      for (double v : values)
        if (!(v > 0.0)) fail(head_line, "tol: every tolerance must be > 0");
      s.tolerance.per_step = values;
    } else if (key == "tuning") {
      (void)number_list(lines, li);  // parsed, unused (as in the original)
    } else if (key == "restart") {
      fail(l.number, "restart (resuming from a status file) is not supported");
    } else if (key == "view" || key == "zoom" || key == "appendStr" || key == "disableCout") {
      // Viewer and output-naming keys: accepted, no effect.
    } else {
      fail(l.number, "unknown key \"" + key + "\"");
    }
  }

  if (!have_energy)
    warn(0, "no \"energy\" line: using SNH (with the original's unmodified Lame parameters), the original's default");
  if (!have_stepper) warn(0, "no \"timeStepper\" line: using projected Newton (\"pn\"), the original's default");
  if (!have_script) warn(0, "no \"script\" line: using \"null\", the original's default");
  if (s.material.model == MaterialModel::kSNH && have_energy)
    warn(0, "SNH imported with snh_parametrization \"original\" (unmodified Lame parameters, as the original)");

  if (shape == Shape::kInput) {
    const std::filesystem::path given(mesh_path);
    const std::filesystem::path file = given.filename();
    std::filesystem::path found = mesh_dir_ / file;
    std::error_code ec;
    bool ok = std::filesystem::is_regular_file(found, ec);
    if (!ok && !file.has_extension()) {  // TetGen pair <name>.node / <name>.ele
      std::filesystem::path node = mesh_dir_ / file;
      node += ".node";
      ok = std::filesystem::is_regular_file(node, ec);
    }
    if (!ok)
      fail(shape_line, "mesh not found: \"" + mesh_path + "\" (looked up by file name as \"" + found.string() +
                           "\" in the mesh directory \"" + mesh_dir_.string() + "\")");
    s.mesh.path = found.lexically_normal().string();
    s.mesh.dimension = 3;
    s.mesh.grid_resolution.reset();
  } else {
    s.mesh.path.clear();
    s.mesh.grid_resolution = resolution;
    s.mesh.dimension = 2;
    if (s.rotation) fail(0, "rotateModel is 3D only (the 2D grid cannot be rotated in the original)");
  }

  const auto errors = s.validation_errors();
  if (!errors.empty()) {
    std::string msg = source_ + ": invalid scene:";
    for (const auto& e : errors) msg += "\n  " + e;
    throw SceneError(msg);
  }
  return s;
}

}  // namespace

std::string_view method_from_dot_stepper(std::string_view n) {
  for (const DotStepper& d : kDotSteppers)
    if (d.original == n) return d.method;
  return {};
}

std::vector<std::string_view> dot_stepper_names() {
  std::vector<std::string_view> out;
  for (const DotStepper& d : kDotSteppers) out.push_back(d.original);
  return out;
}

Scene import_dot_script_text(std::string_view text, std::string_view source, const std::filesystem::path& mesh_dir,
                             std::vector<std::string>* warnings) {
  return Importer(source, mesh_dir, warnings).run(text);
}

Scene import_dot_script(const std::filesystem::path& script, const std::filesystem::path& mesh_dir,
                        std::vector<std::string>* warnings) {
  std::ifstream in(script, std::ios::binary);
  if (!in) throw SceneError(script.string() + ": cannot open script");
  std::ostringstream ss;
  ss << in.rdbuf();
  return import_dot_script_text(ss.str(), script.string(), mesh_dir, warnings);
}

}  // namespace dd_opt::elastodynamics
