#include "bench_plots.hpp"

#ifdef DD_OPT_HAVE_RENDER
#include "dd_opt/render/plot.hpp"
#endif

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

namespace dd_opt::cli {

namespace fs = std::filesystem;

#ifdef DD_OPT_HAVE_RENDER
namespace {

/// |g| / target per iteration of `frame` (0: the last frame) of one simulate run.
bool read_frame_curve(const fs::path& dir, int frame, std::vector<double>& it, std::vector<double>& rel) {
  std::ifstream summary_in(dir / "summary.json"), csv(dir / "iterations.csv");
  if (!summary_in || !csv) return false;
  const nlohmann::json summary = nlohmann::json::parse(summary_in, nullptr, false);
  if (summary.is_discarded() || !summary.contains("frames") || summary["frames"].empty()) return false;
  const auto& frames = summary["frames"];
  const nlohmann::json* record = &frames.back();
  if (frame > 0) {
    record = nullptr;
    for (const auto& f : frames)
      if (f.value("frame", -1) == frame) record = &f;
    if (!record) return false;
  }
  const int wanted = record->value("frame", -1);
  const double target = record->value("target", 0.0);
  if (!(target > 0.0)) return false;
  std::string line;
  std::getline(csv, line);  // frame,iteration,energy,grad_norm,...
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    std::string f, i, energy, g;
    if (!std::getline(row, f, ',') || !std::getline(row, i, ',') || !std::getline(row, energy, ',') ||
        !std::getline(row, g, ','))
      continue;
    if (std::stoi(f) != wanted) continue;
    it.push_back(std::stod(i));
    rel.push_back(std::stod(g) / target);
  }
  return !it.empty();
}

}  // namespace

bool write_gradient_curves_plot(const fs::path& png, const std::string& title, const std::string& x_label,
                                const std::vector<GradientCurve>& curves) {
  std::vector<render::PlotSeries> series;
  for (const auto& c : curves)
    if (!c.x.empty()) series.push_back({c.label, c.x, c.relative_gradient});
  if (series.empty()) return false;
  render::PlotOptions o;
  o.title = title;
  o.x_label = x_label;
  o.y_label = "grad/target";
  o.log_y = true;
  o.references.push_back({1.0, "CN target"});
  if (png.has_parent_path()) fs::create_directories(png.parent_path());
  render::write_png(png, render::plot_lines(series, o));
  return true;
}

bool write_convergence_plot(const fs::path& png, const std::string& title,
                            const std::vector<std::pair<std::string, fs::path>>& runs, int frame) {
  std::vector<GradientCurve> curves;
  for (const auto& [label, dir] : runs) {
    GradientCurve c{label, {}, {}};
    if (read_frame_curve(dir, frame, c.x, c.relative_gradient)) curves.push_back(std::move(c));
  }
  return write_gradient_curves_plot(png, title, "iteration", curves);
}

bool write_sweep_plot(const fs::path& png, const std::string& title, const std::vector<int>& subdomains,
                      const std::vector<double>& it_per_frame, const std::vector<double>& s_per_frame) {
  if (subdomains.empty()) return false;
  render::PlotSeries it{"iterations/frame", {}, it_per_frame, std::nullopt, true};
  render::PlotSeries s{"s/frame", {}, s_per_frame, std::nullopt, true};
  for (int p : subdomains) it.x.push_back(p);
  s.x = it.x;
  render::PlotOptions o;
  o.title = title;
  o.x_label = "subdomains";
  o.log_x = true;
  o.x_ticks = it.x;
  o.log_y = true;
  fs::create_directories(png.parent_path());
  render::write_png(png, render::plot_lines({it, s}, o));
  return true;
}
#else
bool write_gradient_curves_plot(const fs::path&, const std::string&, const std::string&,
                                const std::vector<GradientCurve>&) {
  return false;
}
bool write_convergence_plot(const fs::path&, const std::string&, const std::vector<std::pair<std::string, fs::path>>&,
                            int) {
  return false;
}
bool write_sweep_plot(const fs::path&, const std::string&, const std::vector<int>&, const std::vector<double>&,
                      const std::vector<double>&) {
  return false;
}
#endif

}  // namespace dd_opt::cli
