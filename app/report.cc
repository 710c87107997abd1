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

#include "config/error.h"
#include "plan/planner.h"

namespace autocal::app {

namespace fs = std::filesystem;

namespace {

const cv::Scalar kInk(40, 40, 40), kGrid(225, 225, 225), kLeft(180, 110, 30), kRight(40, 120, 230),
    kAccent(60, 160, 60), kWarn(50, 50, 200);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

void Text(cv::Mat& img, const std::string& t, cv::Point p, double scale = 0.4, const cv::Scalar& c = kInk,
          bool right_align = false, bool centre = false) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(t, kFont, scale, 1, &base);
  if (right_align) p.x -= sz.width;
  if (centre) p.x -= sz.width / 2;
  cv::putText(img, t, p, kFont, scale, c, 1, cv::LINE_AA);
}

// A white canvas with a plotting area, data-to-pixel maps, grid, ticks and labels.
class Plot {
 public:
  // Title on the first line; y label and legend on the second; then the area.
  Plot(int w, int h, const std::string& title, int left = 70, int bottom = 45)
      : img(h, w, CV_8UC3, cv::Scalar(255, 255, 255)), area_(left, 48, w - left - 20, h - 48 - bottom) {
    Text(img, title, {8, 18}, 0.5);
  }
  void X(double lo, double hi, const std::string& label) {
    x0_ = lo, x1_ = hi > lo ? hi : lo + 1;
    xlabel_ = label;
  }
  void Y(double lo, double hi, const std::string& label, bool log = false) {
    ylog_ = log;
    y0_ = log ? std::log10(lo) : lo;
    y1_ = log ? std::log10(hi) : hi;
    if (!(y1_ > y0_)) y1_ = y0_ + 1;
    ylabel_ = label;
  }
  cv::Point At(double x, double y) const {
    const double yy = ylog_ ? std::log10(std::max(y, 1e-300)) : y;
    return {area_.x + static_cast<int>(std::lround((x - x0_) / (x1_ - x0_) * area_.width)),
            area_.y + area_.height - static_cast<int>(std::lround((yy - y0_) / (y1_ - y0_) * area_.height))};
  }
  void Axes(bool integer_x = false, bool y_ticks = true) {
    // y: five even ticks, or whole decades on a log axis.
    std::vector<double> ys;
    if (ylog_) {
      const int lo = static_cast<int>(std::ceil(y0_)), hi = static_cast<int>(std::floor(y1_));
      const int step = std::max(1, (hi - lo + 5) / 6);
      for (int d = lo; d <= hi; d += step) ys.push_back(d);
    } else {
      for (int i = 0; i <= 4; ++i) ys.push_back(y0_ + i / 4.0 * (y1_ - y0_));
    }
    for (double yv : ys) {
      const int py = area_.y + area_.height - static_cast<int>(std::lround((yv - y0_) / (y1_ - y0_) * area_.height));
      cv::line(img, {area_.x, py}, {area_.x + area_.width, py}, kGrid, 1);
      if (y_ticks) Text(img, ylog_ ? "1e" + FormatNumber(yv, 3) : FormatNumber(yv, 3), {area_.x - 6, py + 4}, 0.35, kInk, true);
    }
    // x: five ticks, at whole numbers when the axis counts things.
    for (int i = 0; i <= 4; ++i) {
      double xv = x0_ + i / 4.0 * (x1_ - x0_);
      if (integer_x) xv = std::min(std::floor(x1_), std::max(std::ceil(x0_), std::round(xv))) + 0.0;  // + 0.0: no "-0"
      const int px = At(xv, 0).x;
      cv::line(img, {px, area_.y + area_.height}, {px, area_.y + area_.height + 4}, kInk, 1);
      // A count in full: 3 digits made a 1115th row "1.12e+03", clipped at the edge.
      Text(img, integer_x ? std::to_string(static_cast<long>(xv)) : FormatNumber(xv, 3), {px, area_.y + area_.height + 16}, 0.35,
           kInk, false, true);
    }
    cv::rectangle(img, area_, kInk, 1);
    Text(img, xlabel_, {area_.x + area_.width / 2, area_.y + area_.height + 37}, 0.4, kInk, false, true);
    Text(img, ylabel_, {8, 38}, 0.4);
  }
  void Legend(const std::vector<std::pair<std::string, cv::Scalar>>& items) {
    int x = area_.x + area_.width - 10;
    for (auto it = items.rbegin(); it != items.rend(); ++it) {
      int base = 0;
      const int w = cv::getTextSize(it->first, kFont, 0.4, 1, &base).width;
      x -= w;
      Text(img, it->first, {x, 38}, 0.4, it->second);
      x -= 16;
    }
  }
  const cv::Rect& area() const { return area_; }
  cv::Mat img;

 private:
  cv::Rect area_;
  double x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  bool ylog_ = false;
  std::string xlabel_, ylabel_;
};

std::string ImageUnit(const ReportInput& in) { return model::ImageUnit(in.result.rig.layout); }

struct Residuals {
  std::vector<Eigen::Vector4d> per_sample;  // u_left v_left u_right v_right, predicted − measured
  // Every coordinate's residual standardised by what the fit says it should
  // be: r / (σ̂·√(1 − h)), the row's weight included and h its leverage
  // (the hat matrix's diagonal, Σh = n): a fit absorbs n of the N residuals'
  // spread, most from the rows with few like them. N(0, 1) when the noise
  // model holds. Empty when the fit has no σ̂.
  std::vector<double> standardised;
};

Residuals ComputeResiduals(const ReportInput& in) {
  Residuals out;
  const model::LoopModel model(in.result.rig.layout);
  const Eigen::VectorXd p = in.result.rig.params.Values();
  const bool planar = in.result.rig.layout.left.dimensions == 1;
  for (const model::Sample& s : in.samples) {
    const model::Prediction pr = model.PredictSample(p.data(), s);
    Eigen::Vector4d r(pr.uv_left[0] - s.u_left, planar ? 0 : pr.uv_left[1] - s.v_left, pr.uv_right[0] - s.u_right,
                      planar ? 0 : pr.uv_right[1] - s.v_right);
    out.per_sample.push_back(r);
  }
  const double sigma = in.result.image_sigma;
  const std::vector<int>& free = in.result.free;
  const int n = static_cast<int>(free.size());
  if (!(sigma > 0) || n == 0) return out;
  std::vector<int> column_of(p.size(), -1);
  for (int c = 0; c < n; ++c) column_of[free[c]] = c;
  const int rows = model.ResidualSize(model::ResidualKind::kImage);
  std::vector<Eigen::MatrixXd> jacobians;
  std::vector<Eigen::VectorXd> residuals;
  Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(n, n);
  for (const model::Sample& s : in.samples) {
    Eigen::VectorXd r(rows);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> j(rows, n);
    if (model.Evaluate(model::ResidualKind::kImage, p.data(), s, r.data(), j.data(), column_of.data(), n) !=
        model::EvalStatus::kOk)
      return out;
    jtj += j.transpose() * j;
    jacobians.push_back(j);
    residuals.push_back(r);
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(jtj);
  if (ldlt.info() != Eigen::Success) return out;
  for (size_t i = 0; i < residuals.size(); ++i) {
    const Eigen::MatrixXd h = jacobians[i] * ldlt.solve(jacobians[i].transpose());
    for (int k = 0; k < rows; ++k)
      out.standardised.push_back(residuals[i][k] / (sigma * std::sqrt(std::max(1e-12, 1 - h(k, k)))));
  }
  return out;
}

// 1.4826 × the median absolute deviation: a Gaussian's σ, untouched by a
// few large values.
double RobustSpread(std::vector<double> v) {
  const double m = Median(v);
  for (double& x : v) x = std::abs(x - m);
  return 1.4826 * Median(v);
}

cv::Mat ResidualPlot(const ReportInput& in, const Residuals& res) {
  Plot plot(760, 320, "Residual per configuration (|predicted - measured|, " + ImageUnit(in) + ")");
  double top = 0;
  for (const auto& r : res.per_sample) top = std::max({top, r.head<2>().norm(), r.tail<2>().norm()});
  for (const auto& h : in.validation.held_out) top = std::max({top, h.residual.head<2>().norm(), h.residual.tail<2>().norm()});
  plot.X(-0.5, std::max<double>(res.per_sample.size(), 1) - 0.5, "configuration (sample row)");
  plot.Y(0, top * 1.1 + 1e-12, ImageUnit(in));
  plot.Axes(true);
  if (std::isfinite(in.result.image_sigma)) {
    const int y = plot.At(0, in.result.image_sigma * std::sqrt(2.0)).y;
    for (int x = plot.area().x; x < plot.area().br().x; x += 8) cv::line(plot.img, {x, y}, {x + 4, y}, kAccent, 1);
  }
  for (size_t i = 0; i < res.per_sample.size(); ++i) {
    cv::circle(plot.img, plot.At(i - 0.12, res.per_sample[i].head<2>().norm()), 3, kLeft, cv::FILLED, cv::LINE_AA);
    cv::circle(plot.img, plot.At(i + 0.12, res.per_sample[i].tail<2>().norm()), 3, kRight, cv::FILLED, cv::LINE_AA);
  }
  for (const auto& h : in.validation.held_out) {
    cv::drawMarker(plot.img, plot.At(h.sample - 0.12, h.residual.head<2>().norm()), kLeft, cv::MARKER_TILTED_CROSS, 7);
    cv::drawMarker(plot.img, plot.At(h.sample + 0.12, h.residual.tail<2>().norm()), kRight, cv::MARKER_TILTED_CROSS, 7);
  }
  std::vector<std::pair<std::string, cv::Scalar>> legend{{"left (fit)", kLeft}, {"right (fit)", kRight}};
  if (!in.validation.held_out.empty()) legend.push_back({"x: held out", kInk});
  legend.push_back({"- - sigma*sqrt2", kAccent});
  plot.Legend(legend);
  return plot.img;
}

// What the histogram's shape says: a core narrower than N(0, 1) with the
// spread carried by a few large residuals is a heavy tail, not a noise model
// too pessimistic.
std::string HistogramVerdict(const Residuals& res) {
  const double width = RobustSpread(res.standardised);
  if (!std::isfinite(width)) return "no standardised residuals (the fit has no sigma-hat)";
  std::string verdict = "robust width (1.4826 MAD) " + FormatNumber(width, 2);
  if (width < 0.8) return verdict + ": a narrow core; a few large residuals (heavy tails) carry sigma-hat";
  if (width > 1.25) return verdict + ": wider than N(0,1), the noise larger than sigma-hat says";
  return verdict + ": as N(0,1)";
}

cv::Mat HistogramPlot(const ReportInput& in, const Residuals& res) {
  Plot plot(560, 340, "Standardised residuals against the noise model N(0, 1)", 70, 65);
  constexpr int kBins = 32;
  constexpr double kLo = -4, kHi = 4, kWidth = (kHi - kLo) / kBins;
  std::vector<int> count(kBins, 0);
  int outside = 0;
  for (double z : res.standardised) {
    const int b = static_cast<int>(std::floor((z - kLo) / kWidth));
    if (b < 0 || b >= kBins) ++outside;
    else ++count[b];
  }
  const double n = static_cast<double>(res.standardised.size());
  const double peak = std::max<double>(*std::max_element(count.begin(), count.end()), n * kWidth / std::sqrt(2 * M_PI));
  Text(plot.img, "robust width (1.4826 MAD): " + FormatNumber(RobustSpread(res.standardised), 2) + " (1 for N(0, 1))",
       {8, plot.img.rows - 8}, 0.35);
  plot.X(kLo, kHi, "r / (sigma-hat sqrt(1 - h)), h the leverage (sigma-hat = " + FormatNumber(in.result.image_sigma, 3) + " " +
                       ImageUnit(in) + ")");
  plot.Y(0, peak * 1.15 + 1, "count");
  plot.Axes();
  for (int b = 0; b < kBins; ++b) {
    const cv::Point a = plot.At(kLo + b * kWidth, count[b]), c = plot.At(kLo + (b + 1) * kWidth, 0);
    cv::rectangle(plot.img, cv::Rect(a, c + cv::Point(-1, 0)), kLeft, cv::FILLED);
  }
  cv::Point last;
  for (int i = 0; i <= 160; ++i) {
    const double z = kLo + (kHi - kLo) * i / 160;
    const cv::Point p = plot.At(z, n * kWidth * std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI));
    if (i) cv::line(plot.img, last, p, kWarn, 2, cv::LINE_AA);
    last = p;
  }
  plot.Legend({{std::to_string(res.standardised.size()) + " coordinates, " + std::to_string(outside) + " beyond 4",
                kLeft},
               {"N(0,1)", kWarn}});
  return plot.img;
}

cv::Mat CostPlot(const ReportInput& in) {
  const auto& r = in.result;
  Plot plot(560, 320, std::string("Cost ") + (r.loss == solver::LossKind::kNone ? "0.5 sum r^2" : "0.5 sum rho(r^2)") +
                          " at the start and after each accepted step");
  const auto& c = r.cost_history;
  double lo = 1e300, hi = 0;
  for (double v : c)
    if (v > 0) lo = std::min(lo, v), hi = std::max(hi, v);
  if (c.empty() || !(hi > 0)) lo = 1e-3, hi = 1;
  plot.X(0, std::max<double>(1, c.size() - 1),
         "accepted step (" + std::to_string(r.accepted_steps) + " of " + std::to_string(r.iterations) +
             " iterations; a rejected one changes no cost)");
  plot.Y(lo / 2, hi * 2, "cost", true);
  plot.Axes(true);
  for (size_t i = 0; i < c.size(); ++i) {
    if (i) cv::line(plot.img, plot.At(i - 1, c[i - 1]), plot.At(i, c[i]), kLeft, 2, cv::LINE_AA);
    cv::circle(plot.img, plot.At(i, c[i]), 3, kLeft, cv::FILLED, cv::LINE_AA);
  }
  return plot.img;
}

// One row per free parameter: the ±3σ bar around the estimate (at 0, in σ
// units) and, when simulated, where the truth lies.
cv::Mat ParameterPlot(const ReportInput& in) {
  const auto& r = in.result;
  const int rows = static_cast<int>(r.free.size());
  const int row_h = 15, left = 150, w = 760;
  Plot plot(w, 48 + rows * row_h + 50, in.truth ? "Estimates with +-3 sigma bars; dot: the truth, in sigma from the estimate"
                                                : "Estimates with +-3 sigma bars (in sigma units)", left);
  plot.X(-5, 5, "(value - estimate) / sigma");
  plot.Y(0, rows, "");
  plot.Axes(false, false);
  for (int k = 0; k < rows; ++k) {
    const int i = r.free[k];
    const double y = rows - k - 0.5;
    const double sd = r.std_dev[i];
    Text(plot.img, r.rig.params[i].name, {left - 6, plot.At(0, y).y + 4}, 0.35, kInk, true);
    cv::line(plot.img, plot.At(-3, y), plot.At(3, y), kLeft, 2);
    cv::circle(plot.img, plot.At(0, y), 3, kLeft, cv::FILLED, cv::LINE_AA);
    if (in.truth && sd > 0) {
      const double z = (in.truth->params[i].value - r.rig.params[i].value) / sd;
      const double zc = std::max(-4.9, std::min(4.9, z));
      cv::circle(plot.img, plot.At(zc, y), 4, std::abs(z) > 3 ? kWarn : kAccent, cv::FILLED, cv::LINE_AA);
    }
  }
  return plot.img;
}

cv::Mat SingularPlot(const ReportInput& in) {
  Plot plot(560, 320, "Singular values of the column-scaled Jacobian (/ largest)");
  const auto& sv = in.identifiability.singular_values;
  const double top = sv.empty() ? 1 : sv.front();
  double lo = 1;
  for (double s : sv) lo = std::min(lo, std::max(s / top, 1e-16));
  const double floor = std::min(lo, in.null_threshold) / 10;
  plot.X(0.5, std::max<double>(1, sv.size()) + 0.5, "index (largest first)");
  plot.Y(floor, 2, "sigma_i / sigma_1", true);
  plot.Axes(true);
  for (size_t i = 0; i < sv.size(); ++i) {
    const double v = std::max(sv[i] / top, 1e-16);
    cv::line(plot.img, plot.At(i + 1.0, floor), plot.At(i + 1.0, v), v < in.null_threshold ? kWarn : kLeft, 3);
  }
  for (const auto& [level, colour, name] : {std::tuple{in.null_threshold, kWarn, "null (unidentifiable) below"},
                                            std::tuple{in.weak_threshold, kRight, "weak below"}}) {
    const int y = plot.At(0, level).y;
    for (int x = plot.area().x; x < plot.area().br().x; x += 8) cv::line(plot.img, {x, y}, {x + 4, y}, colour, 2);
    int base = 0;
    const cv::Size sz = cv::getTextSize(name, kFont, 0.4, 1, &base);
    const cv::Point at(plot.area().br().x - sz.width - 6, y - 4);
    cv::rectangle(plot.img, cv::Rect(at.x - 2, at.y - sz.height - 2, sz.width + 4, sz.height + 5),
                  cv::Scalar(255, 255, 255), cv::FILLED);
    Text(plot.img, name, at, 0.4, colour);
  }
  return plot.img;
}

// Where the tips fall in each image: the samples' measured coordinates over
// the planner's coverage grid (plan.coverage_x × coverage_y, docs/PLAN.md),
// cells holding a tip shaded. Only for two-dimensional cameras with a size.
// The cells of the planner's grid that hold a measured tip, per camera.
std::array<int, 2> CoveredCells(const ReportInput& in) {
  std::array<int, 2> covered{0, 0};
  const model::RigLayout& l = in.result.rig.layout;
  for (int c = 0; c < 2; ++c) {
    std::vector<char> seen(static_cast<size_t>(in.coverage_x) * in.coverage_y, 0);
    for (const model::Sample& s : in.samples) {
      const int cell = plan::CoverageCell(c == 0 ? l.left : l.right, c == 0 ? s.u_left : s.u_right,
                                          c == 0 ? s.v_left : s.v_right, in.coverage_x, in.coverage_y);
      if (cell >= 0 && !seen[cell]) seen[cell] = 1, ++covered[c];
    }
  }
  return covered;
}

cv::Mat CoveragePlot(const ReportInput& in) {
  const model::RigLayout& l = in.result.rig.layout;
  constexpr int kW = 320;
  const int kGx = in.coverage_x, kGy = in.coverage_y;
  const int kH = l.left.width > 0 ? kW * l.left.height / l.left.width : 240;
  cv::Mat img(kH + 70, 2 * kW + 60, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::array<int, 2> covered = CoveredCells(in);
  for (int c = 0; c < 2; ++c) {
    const model::CameraLayout& cl = c == 0 ? l.left : l.right;
    const cv::Rect box(20 + c * (kW + 20), 48, kW, kH);
    std::vector<int> count(kGx * kGy, 0);
    std::vector<cv::Point2d> tips;
    for (const model::Sample& s : in.samples) {
      const double u = c == 0 ? s.u_left : s.u_right, v = c == 0 ? s.v_left : s.v_right;
      const int cell = plan::CoverageCell(cl, u, v, kGx, kGy);
      if (cell < 0) continue;
      ++count[cell];
      tips.emplace_back(box.x + u / cl.width * kW, box.y + v / cl.height * kH);
    }
    for (int cy = 0; cy < kGy; ++cy)
      for (int cx = 0; cx < kGx; ++cx) {
        const cv::Rect cell(box.x + cx * kW / kGx, box.y + cy * kH / kGy, kW / kGx, kH / kGy);
        if (count[cy * kGx + cx]) cv::rectangle(img, cell, cv::Scalar(232, 245, 232), cv::FILLED);
        cv::rectangle(img, cell, kGrid, 1);
      }
    for (const cv::Point2d& p : tips)
      cv::circle(img, cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))), 2,
                 c == 0 ? kLeft : kRight, cv::FILLED, cv::LINE_AA);
    cv::rectangle(img, box, kInk, 1);
    Text(img, std::string(c == 0 ? "left" : "right") + " image: tips in " + std::to_string(covered[c]) + " of " +
                  std::to_string(kGx * kGy) + " cells",
         {box.x, box.y + kH + 18}, 0.4, c == 0 ? kLeft : kRight);
  }
  Text(img, "Where the measured tips fall in each image (" + std::to_string(in.samples.size()) + " samples)", {8, 18},
       0.5);
  Text(img, "on the planner's grid; `autocal plan` counts the cells where the nominal rig puts the tips", {8, 36},
       0.35);
  return img;
}

cv::Mat ThumbnailSheet(const std::vector<Thumbnail>& thumbs) {
  constexpr int kCell = 64, kCols = 8;
  const int rows = (static_cast<int>(thumbs.size()) + kCols - 1) / kCols;
  cv::Mat sheet(30 + rows * (kCell + 18), kCols * (2 * kCell + 12), CV_8UC3, cv::Scalar(255, 255, 255));
  Text(sheet, "Detections: left | right crop around the tip, per configuration", {6, 20}, 0.5);
  for (size_t k = 0; k < thumbs.size(); ++k) {
    const int x = static_cast<int>(k % kCols) * (2 * kCell + 12), y = 30 + static_cast<int>(k / kCols) * (kCell + 18);
    for (int c = 0; c < 2; ++c) {
      const cv::Mat& t = c ? thumbs[k].right : thumbs[k].left;
      if (t.empty()) continue;
      cv::Mat big, colour;
      cv::resize(t, big, cv::Size(kCell, kCell), 0, 0, cv::INTER_NEAREST);
      if (big.channels() == 1) cv::cvtColor(big, colour, cv::COLOR_GRAY2BGR);
      else colour = big;
      cv::line(colour, {kCell / 2 - 4, kCell / 2}, {kCell / 2 + 4, kCell / 2}, kAccent, 1);
      cv::line(colour, {kCell / 2, kCell / 2 - 4}, {kCell / 2, kCell / 2 + 4}, kAccent, 1);
      colour.copyTo(sheet(cv::Rect(x + c * (kCell + 2), y, kCell, kCell)));
    }
    Text(sheet, "configuration " + std::to_string(thumbs[k].configuration), {x, y + kCell + 13}, 0.35);
  }
  return sheet;
}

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
    const std::string verdict = g.failed                   ? "not predicted: the fit without it did not converge"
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
  s << "validation: " << in.validation.message << "\n" << GroupTable(in, false);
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
  return s.str();
}

bool WriteReport(const ReportInput& in, const std::string& dir, std::vector<std::string>* written,
                 std::string* error) {
  std::error_code ec;
  fs::create_directories(fs::path(dir) / "plots", ec);
  if (ec) {
    *error = dir + ": cannot create the report folder (" + ec.message() + ").";
    return false;
  }
  const Residuals res = ComputeResiduals(in);
  std::vector<std::pair<std::string, cv::Mat>> plots{
      {"residuals", ResidualPlot(in, res)}, {"histogram", HistogramPlot(in, res)}, {"cost", CostPlot(in)},
      {"parameters", ParameterPlot(in)},   {"singular_values", SingularPlot(in)}};
  if (HasCoverage(in)) plots.emplace_back("coverage", CoveragePlot(in));
  if (!in.thumbnails.empty()) plots.emplace_back("detections", ThumbnailSheet(in.thumbnails));
  std::map<std::string, std::string> embedded;
  for (const auto& [name, img] : plots) {
    std::vector<uchar> png;
    cv::imencode(".png", img, png);
    const std::string path = (fs::path(dir) / "plots" / (name + ".png")).string();
    if (!config::WriteFileAtomically(path, std::string(png.begin(), png.end()), error)) return false;
    written->push_back(path);
    embedded[name] = Base64(png);
  }

  const auto& r = in.result;
  std::ostringstream md;
  const std::string title = "autocal " + in.command + ": " + in.name;
  md << "# " << title << "\n\n";
  md << "Config: `" << in.config_path << "`\n\n";
  md << "- **Status:** " << solver::StatusNames()(r.status) << " — " << r.message << "\n";
  const std::string unit = ImageUnit(in);
  md << "- **Fit:** " << solver::FitFigures(r, in.unit) << "; " << in.samples.size() << " samples\n";
  md << "- **Validation:** " << in.validation.message << "\n" << GroupTable(in, true);
  if (std::isfinite(in.validation.median_tip)) md << "- " << HeldOutTipLine(in) << "\n";
  md << "- **Identifiability at the estimate:** " << in.identifiability.message << "\n";
  if (HasCoverage(in)) md << "- **Image coverage:** " << CoverageLine(in) << "\n";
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
      const double z = std::abs(in.truth->params[i].value - r.rig.params[i].value) / r.std_dev[i];
      if (z > worst) worst = z, worst_name = r.rig.params[i].name;
    }
    md << "- **Against the truth:** every free parameter within " << FormatNumber(worst, 3) << " σ (worst " << worst_name
       << ")\n";
  }
  auto unit_of = [&](int i) { return model::ParameterUnit(r.rig.params[i].name, in.unit, r.rig.layout); };
  md << "\n## Parameters\n\n| parameter | unit | estimate | std |" << (in.truth ? " truth |" : "")
     << "\n|---|---|---|---|" << (in.truth ? "---|" : "") << "\n";
  for (int i : r.free) {
    md << "| " << r.rig.params[i].name << " | " << unit_of(i) << " | " << FormatNumber(r.rig.params[i].value, 9) << " | "
       << FormatNumber(r.std_dev[i], 3) << " |";
    if (in.truth) md << " " << FormatNumber(in.truth->params[i].value, 9) << " |";
    md << "\n";
  }
  if (!in.tracking.empty()) md << "\n## Tracking\n\n```\n" << in.tracking << "```\n";
  md << "\n## Files\n\n";
  for (const std::string& f : in.files) md << "- `" << f << "`\n";
  md << "- `plots/*.png`, `report.html`\n";
  const std::string md_path = (fs::path(dir) / "summary.md").string();
  if (!config::WriteFileAtomically(md_path, md.str(), error)) return false;
  written->push_back(md_path);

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
  html << "<li>" << Html(in.identifiability.message) << "</li></ul>\n";
  auto img = [&](const std::string& name, const std::string& caption, const std::string& note = "") {
    if (!embedded.count(name)) return;
    html << "<h2>" << caption << "</h2>\n<img alt=\"" << name << "\" src=\"data:image/png;base64," << embedded[name]
         << "\">\n";
    if (!note.empty()) html << "<p>" << Html(note) << "</p>\n";
  };
  img("residuals", "Residuals per configuration");
  img("histogram", "Residual histogram",
      "Each residual divided by the σ̂ the fit gives it, σ̂·√(1 − h) with h its leverage; " + HistogramVerdict(res) +
          ".");
  img("cost", "Cost per accepted step");
  img("parameters", "Parameter estimates");
  img("singular_values", "Identifiability: singular values");
  img("coverage", "Image coverage", HasCoverage(in) ? "T" + CoverageLine(in).substr(1) + "." : "");
  img("detections", "Detections");
  html << "<h2>Parameters</h2>\n<table><tr><th>parameter</th><th>unit</th><th>estimate</th><th>std</th>"
       << (in.truth ? "<th>truth</th>" : "") << "</tr>\n";
  for (int i : r.free) {
    html << "<tr><td>" << r.rig.params[i].name << "</td><td>" << Html(unit_of(i)) << "</td><td>"
         << FormatNumber(r.rig.params[i].value, 9) << "</td><td>"
         << FormatNumber(r.std_dev[i], 3) << "</td>";
    if (in.truth) html << "<td>" << FormatNumber(in.truth->params[i].value, 9) << "</td>";
    html << "</tr>\n";
  }
  html << "</table>\n";
  if (!in.tracking.empty()) html << "<h2>Tracking</h2>\n<pre>" << Html(in.tracking) << "</pre>\n";
  html << "<h2>Files</h2>\n<ul>";
  for (const std::string& f : in.files) html << "<li><code>" << Html(f) << "</code></li>";
  html << "</ul>\n</body></html>\n";
  const std::string html_path = (fs::path(dir) / "report.html").string();
  if (!config::WriteFileAtomically(html_path, html.str(), error)) return false;
  written->push_back(html_path);
  return true;
}

}  // namespace autocal::app
