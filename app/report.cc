#include "app/report.h"

#include "base/numbers.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <tuple>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/report_plots.h"
#include "config/error.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

std::string Base64(const std::vector<uchar>& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = bytes[i] << 16 | (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// The free parameters most entangled with the others: largest variance
// inflation cov_ii·(cov⁻¹)_ii (1 for a parameter independent of the rest).
std::vector<std::pair<std::string, double>> Weakest(const solver::CalibrationResult& r, size_t count) {
  std::vector<std::pair<std::string, double>> out;
  const Eigen::MatrixXd& c = r.covariance;
  if (c.rows() == 0 || !c.allFinite()) return out;
  const Eigen::MatrixXd inv = c.inverse();
  for (int k = 0; k < c.rows(); ++k) out.emplace_back(r.rig.params[r.free[k]].name, std::sqrt(c(k, k) * inv(k, k)));
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  if (out.size() > count) out.resize(count);
  return out;
}

}  // namespace

// Leave-one-group-out validation, one row per group: what it holds, the
// held-out error of the fit that never saw it, its tip error, the verdict.
std::string GroupTable(const ReportInput& in, bool markdown) {
  const solver::ValidationResult& v = in.validation;
  if (v.groups.empty()) return "";
  std::ostringstream t;
  const std::string unit = ImageUnit(in);
  if (markdown)
    t << "\n| " << v.group_by << " | samples | held-out RMS (" << unit << ") | held-out tip error, median (" << in.unit
      << ") | |\n|---|---|---|---|---|\n";
  else
    t << "  " << std::left << std::setw(14) << v.group_by << std::right << std::setw(8) << "samples" << std::setw(14)
      << ("RMS " + unit) << std::setw(16) << ("tip " + in.unit) << "\n";
  for (const solver::GroupScore& g : v.groups) {
    const std::string verdict = g.failed                   ? "not predicted: " + g.failure
                                : !std::isfinite(g.rms_px) ? "not scored"
                                : g.generalises            ? "ok"
                                                           : "does not generalise";
    if (markdown)
      t << "| " << g.label << " | " << g.samples << " | " << FormatNumber(g.rms_px, 3) << " | " << FormatNumber(g.median_tip, 3) << " | "
        << verdict << " |\n";
    else
      t << "  " << std::left << std::setw(14) << g.label << std::right << std::setw(8) << g.samples << std::setw(14)
        << FormatNumber(g.rms_px, 3) << std::setw(16) << FormatNumber(g.median_tip, 3) << "  " << verdict << "\n";
  }
  return t.str();
}

// Both cameras two-dimensional with a size: the coverage can be counted.
static bool HasCoverage(const ReportInput& in) {
  const model::RigLayout& l = in.result.rig.layout;
  return l.left.dimensions == 2 && l.right.dimensions == 2 && l.left.width > 0 && l.right.width > 0 &&
         l.left.height > 0 && l.right.height > 0;
}

static std::string CoverageLine(const ReportInput& in) {
  const std::array<int, 2> covered = CoveredCells(in);
  return "the measured tips lie in " + std::to_string(covered[0]) + " (left) and " + std::to_string(covered[1]) +
         " (right) of the " + std::to_string(in.coverage_x * in.coverage_y) + " cells of the planner's " +
         std::to_string(in.coverage_x) + " × " + std::to_string(in.coverage_y) +
         " grid (`autocal plan` counts the cells where the nominal rig puts the planned tips)";
}

// The held-out tip error, the same line in the console, summary.md and the report.
static std::string HeldOutTipLine(const ReportInput& in) {
  return "Held-out tip error (the arm model's tip against the tip triangulated from the held-out images): median " +
         FormatNumber(in.validation.median_tip, 3) + " " + in.unit + ", 95 % " + FormatNumber(in.validation.p95_tip, 3) + " " + in.unit;
}

std::string ShortSummary(const ReportInput& in) {
  const auto& r = in.result;
  std::ostringstream s;
  s << "status: " << solver::StatusNames()(r.status) << "; " << solver::FitFigures(r, in.unit) << "; "
    << in.samples.size() << " samples\n";
  s << "validation: " << in.validation.message;
  if (!in.cautions.empty()) s << " That holds for its predictions; for its parameters, see the caution below.";
  s << "\n" << GroupTable(in, false);
  if (std::isfinite(in.validation.median_tip)) s << HeldOutTipLine(in) << "\n";
  const auto weak = r.IsSolutionUsable() ? Weakest(r, 3) : std::vector<std::pair<std::string, double>>();
  if (!weak.empty()) {
    s << "weakest parameters (most entangled; std):";
    for (const auto& [name, vif] : weak) {
      const int i = r.rig.params.Find(name);
      s << " " << name << " (" << FormatNumber(r.std_dev[i], 3) << ", inflation " << FormatNumber(vif, 2) << "x)";
    }
    s << "\n";
  }
  for (const std::string& c : in.cautions) s << "caution: " << c << "\n";
  for (const std::string& c : in.notes) s << "note: " << c << "\n";
  return s.str();
}

namespace {

// Each plot written as plots/NAME.png, and kept base64-encoded by name for
// the HTML page.
bool WritePlots(const ReportInput& in, const Residuals& res, const std::string& dir,
                std::map<std::string, std::string>* embedded, std::vector<std::string>* written, std::string* error) {
  std::vector<std::pair<std::string, cv::Mat>> plots{
      {"residuals", ResidualPlot(in, res)}, {"histogram", HistogramPlot(in, res)}, {"cost", CostPlot(in)},
      {"parameters", ParameterPlot(in)},   {"singular_values", SingularPlot(in)}};
  if (!ResidualStructure(in, res).empty()) plots.emplace_back("structure", StructurePlot(in, res));
  if (HasCoverage(in)) plots.emplace_back("coverage", CoveragePlot(in));
  if (!in.thumbnails.empty()) plots.emplace_back("detections", ThumbnailSheet(in.thumbnails));
  for (const auto& [name, img] : plots) {
    std::vector<uchar> png;
    cv::imencode(".png", img, png);
    const std::string path = (fs::path(dir) / "plots" / (name + ".png")).string();
    if (!config::WriteFileAtomically(path, std::string(png.begin(), png.end()), error)) return false;
    written->push_back(path);
    (*embedded)[name] = Base64(png);
  }

  return true;
}

std::string Title(const ReportInput& in) { return "autocal " + in.command + ": " + in.name; }

// The prior column of the parameter table: "" when no parameter has a
// prior (no column), "—" for one without, else its std and what holds it.
std::string PriorCell(const solver::CalibrationResult& r, int i) {
  if (r.priors.empty()) return "";
  const model::Parameter& p = r.rig.params[i];
  for (const solver::PriorHold& h : r.priors)
    if (h.name == p.name)
      return FormatNumber(h.prior_std, 3) + (h.Held()         ? " (the prior holds it)"
                                             : h.Determined() ? " (the data determine it)"
                                                              : " (prior and data share it)");
  return "—";
}

// summary.md: the figures, the parameter table, the tracking and the files.
std::string SummaryMarkdown(const ReportInput& in) {
  const auto& r = in.result;
  std::ostringstream md;
  const std::string title = Title(in);
  md << "# " << title << "\n\n";
  md << "Config: `" << in.config_path << "`\n\n";
  md << "- **Status:** " << solver::StatusNames()(r.status) << " — " << r.message << "\n";
  md << "- **Fit:** " << solver::FitFigures(r, in.unit) << "; " << in.samples.size() << " samples\n";
  md << "- **Validation:** " << in.validation.message << "\n" << GroupTable(in, true);
  if (std::isfinite(in.validation.median_tip)) md << "- " << HeldOutTipLine(in) << "\n";
  md << "- **Identifiability at the estimate:** " << in.identifiability.message << "\n";
  if (const std::string weak = solver::WeakTipSentence(r.tip_uncertainty, in.unit); !weak.empty())
    md << "- **Weak direction:** " << weak << "\n";
  if (const std::string priors = solver::PriorSentence(r.priors, r.rig.layout, in.unit); !priors.empty())
    md << "- **Priors:** " << priors << "\n";
  for (const std::string& c : in.cautions) md << "- **Caution:** " << c << "\n";
  for (const std::string& c : in.notes) md << "- **Note:** " << c << "\n";
  if (HasCoverage(in)) md << "- **Image coverage:** " << CoverageLine(in) << "\n";
  if (const std::string structure = StructureLine(ResidualStructure(in, ComputeResiduals(in))); !structure.empty())
    md << "- **Residual structure:** " << structure << " (plots/structure.png)\n";
  const auto weak = r.IsSolutionUsable() ? Weakest(r, 5) : std::vector<std::pair<std::string, double>>();
  if (!weak.empty()) {
    md << "- **Weakest parameters** (variance inflation: how much the others' uncertainty widens it):";
    for (const auto& [name, vif] : weak) md << " " << name << " " << FormatNumber(vif, 2) << "×;";
    md << "\n";
  }
  if (in.truth && r.IsSolutionUsable()) {
    double worst = 0;
    std::string worst_name;
    for (int i : r.free) {
      const double z =
          std::abs(model::ParameterDifference(r.rig.params[i].name, in.truth->params[i].value, r.rig.params[i].value)) /
          r.std_dev[i];
      if (z > worst) worst = z, worst_name = r.rig.params[i].name;
    }
    md << "- **Against the truth:** every free parameter within " << FormatNumber(worst, 3) << " σ (worst " << worst_name
       << ")\n";
  }
  auto unit_of = [&](int i) { return model::ParameterUnit(r.rig.params[i].name, in.unit, r.rig.layout); };
  const bool priors = !r.priors.empty();
  md << "\n## Parameters\n\n| parameter | unit | estimate | std |" << (priors ? " prior std |" : "")
     << (in.truth ? " truth |" : "") << "\n|---|---|---|---|" << (priors ? "---|" : "") << (in.truth ? "---|" : "")
     << "\n";
  for (int i : r.free) {
    md << "| " << r.rig.params[i].name << " | " << unit_of(i) << " | " << FormatNumber(r.rig.params[i].value, 9) << " | "
       << FormatNumber(r.std_dev[i], 3) << " |";
    if (priors) md << " " << PriorCell(r, i) << " |";
    if (in.truth) md << " " << FormatNumber(in.truth->params[i].value, 9) << " |";
    md << "\n";
  }
  if (!in.lens_models.fits.empty())
    md << "\n## Lens models\n\nEvery lens model fitted to these samples (check.models; docs/CONFIG.md, "
          "\"Which lens model\"):\n\n```\n"
       << solver::FormatModelChoice(in.lens_models) << "```\n";
  if (!in.tracking.empty()) md << "\n## Tracking\n\n```\n" << in.tracking << "```\n";
  md << "\n## Files\n\n";
  for (const std::string& f : in.files) md << "- `" << f << "`\n";
  md << "- `plots/*.png`, `report.html`\n";
  return md.str();
}

// The lens models' comparison as a table and its findings.
std::string LensModelsHtml(const solver::ModelChoice& choice) {
  auto px = [](double x) { return std::isfinite(x) ? FormatNumber(x, 3) : std::string("—"); };
  std::ostringstream html;
  html << "<h2>Lens models</h2>\n<p>Every lens model fitted to these samples, from this fit's estimate "
          "(check.models); the least BIC is chosen.</p>\n<table><tr><th>lens model</th><th>free</th>"
          "<th>fit RMS (px)</th><th>held-out (px)</th><th>ΔBIC</th></tr>\n";
  for (size_t i = 0; i < choice.fits.size(); ++i) {
    const solver::LensFit& f = choice.fits[i];
    const bool chosen = static_cast<int>(i) == choice.chosen;
    html << "<tr" << (chosen ? " class=\"ok\"" : "") << "><td>" << Html(f.candidate.label) << (chosen ? " (chosen)" : "")
         << "</td><td>" << f.free_parameters << "</td>";
    if (f.usable)
      html << "<td>" << px(f.rms_px) << "</td><td>" << px(f.held_out_px) << "</td><td>"
           << std::lround(f.delta_bic) << "</td>";
    else
      html << "<td colspan=\"3\">did not fit: " << Html(f.failure) << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n<ul>";
  for (const std::string& s : choice.findings) html << "<li>" << Html(s) << "</li>";
  html << "</ul>\n";
  return html.str();
}

// report.html: the same figures as summary.md with the plots embedded.
std::string ReportHtml(const ReportInput& in, const Residuals& res, const std::map<std::string, std::string>& embedded) {
  const auto& r = in.result;
  const std::string title = Title(in);
  auto unit_of = [&](int i) { return model::ParameterUnit(r.rig.params[i].name, in.unit, r.rig.layout); };
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << Html(title)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
          "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}"
          "td:first-child{text-align:left}pre{background:#f4f4f4;padding:8px;overflow-x:auto}"
          ".ok{color:#2a7}.bad{color:#c33}img{max-width:100%;border:1px solid #ddd;margin:6px 0}</style>"
          "</head><body>\n";
  html << "<h1>" << Html(title) << "</h1>\n<p>Config: <code>" << Html(in.config_path) << "</code></p>\n";
  html << "<p class=\"" << (r.IsSolutionUsable() ? "ok" : "bad") << "\"><b>" << solver::StatusNames()(r.status)
       << "</b>: " << Html(r.message) << "</p>\n";
  html << "<ul><li>" << Html(solver::FitFigures(r, in.unit)) << "; " << in.samples.size()
       << " samples</li>\n<li class=\""
       << (in.validation.generalises ? "ok" : "bad") << "\">" << Html(in.validation.message) << "</li>\n";
  if (std::isfinite(in.validation.median_tip))
    html << "<li>" << Html(HeldOutTipLine(in)) << "</li>\n";
  html << "<li>" << Html(in.identifiability.message) << "</li>\n";
  if (const std::string weak = solver::WeakTipSentence(r.tip_uncertainty, in.unit); !weak.empty())
    html << "<li class=\"bad\">Weak direction: " << Html(weak) << "</li>\n";
  if (const std::string priors = solver::PriorSentence(r.priors, r.rig.layout, in.unit); !priors.empty())
    html << "<li>Priors: " << Html(priors) << "</li>\n";
  for (const std::string& c : in.cautions) html << "<li class=\"bad\">Caution: " << Html(c) << "</li>\n";
  for (const std::string& c : in.notes) html << "<li>Note: " << Html(c) << "</li>\n";
  html << "</ul>\n";
  auto img = [&](const std::string& name, const std::string& caption, const std::string& note = "") {
    if (!embedded.count(name)) return;
    html << "<h2>" << caption << "</h2>\n<img alt=\"" << name << "\" src=\"data:image/png;base64," << embedded.at(name)
         << "\">\n";
    if (!note.empty()) html << "<p>" << Html(note) << "</p>\n";
  };
  img("residuals", "Residuals per configuration");
  img("histogram", "Residual histogram",
      "Each residual divided by the σ̂ the fit gives it, σ̂·√(1 − h) with h its leverage; " + HistogramVerdict(res) +
          ".");
  img("structure", "Residuals against the joints, the distance from the base and the image radius",
      "Each sample's residual coordinates (dots: u and v of the left and right images) against each joint's reading and "
      "the tip's distance from the base, and each camera's residual along the ray from its principal point against the "
      "tip's distance from it, with their means over " + std::to_string(kStructureBins) +
          " equal-count bins (lines; v in green): " + StructureLine(ResidualStructure(in, res)) + ".");
  img("cost", "Cost per accepted step");
  img("parameters", "Parameter estimates");
  img("singular_values", "Identifiability: singular values");
  img("coverage", "Image coverage", HasCoverage(in) ? "T" + CoverageLine(in).substr(1) + "." : "");
  img("detections", "Detections");
  html << "<h2>Parameters</h2>\n<table><tr><th>parameter</th><th>unit</th><th>estimate</th><th>std</th>"
       << (r.priors.empty() ? "" : "<th>prior std</th>") << (in.truth ? "<th>truth</th>" : "") << "</tr>\n";
  for (int i : r.free) {
    html << "<tr><td>" << r.rig.params[i].name << "</td><td>" << Html(unit_of(i)) << "</td><td>"
         << FormatNumber(r.rig.params[i].value, 9) << "</td><td>"
         << FormatNumber(r.std_dev[i], 3) << "</td>";
    if (!r.priors.empty()) html << "<td>" << Html(PriorCell(r, i)) << "</td>";
    if (in.truth) html << "<td>" << FormatNumber(in.truth->params[i].value, 9) << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n";
  if (!in.lens_models.fits.empty()) html << LensModelsHtml(in.lens_models);
  if (!in.tracking.empty()) html << "<h2>Tracking</h2>\n<pre>" << Html(in.tracking) << "</pre>\n";
  html << "<h2>Files</h2>\n<ul>";
  for (const std::string& f : in.files) html << "<li><code>" << Html(f) << "</code></li>";
  html << "</ul>\n</body></html>\n";
  return html.str();
}

}  // namespace

bool WriteReport(const ReportInput& in, const std::string& dir, std::vector<std::string>* written,
                 std::string* error) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "plots", ec);
  if (ec) {
    *error = dir + ": cannot create the report folder (" + ec.message() + ").";
    return false;
  }
  const Residuals res = ComputeResiduals(in);
  std::map<std::string, std::string> embedded;
  if (!WritePlots(in, res, dir, &embedded, written, error)) return false;
  const std::string md_path = (fs::path(dir) / "summary.md").string();
  if (!config::WriteFileAtomically(md_path, SummaryMarkdown(in), error)) return false;
  written->push_back(md_path);
  const std::string html_path = (fs::path(dir) / "report.html").string();
  if (!config::WriteFileAtomically(html_path, ReportHtml(in, res, embedded), error)) return false;
  written->push_back(html_path);
  return true;
}

}  // namespace autocal::app
