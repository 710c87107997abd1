// The report's plots: each a cv::Mat drawn with OpenCV, for report.cc to
// write and embed.
#include "app/report_plots.h"

#include <algorithm>
#include <numeric>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include "base/numbers.h"
#include "plan/planner.h"

namespace autocal::app {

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
      // A count, or a value of 1000 or more (pixels across a large image),
      // in full: 3 digits made a 1115th row "1.12e+03", clipped at the edge.
      const bool whole = integer_x || std::abs(xv) >= 1000;
      Text(img, whole ? std::to_string(std::lround(xv)) : FormatNumber(xv, 3), {px, area_.y + area_.height + 16}, 0.35,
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

// 1.4826 × the median absolute deviation: a Gaussian's σ, untouched by a
// few large values.
double RobustSpread(std::vector<double> v) {
  const double m = Median(v);
  for (double& x : v) x = std::abs(x - m);
  return 1.4826 * Median(v);
}

}  // namespace

std::string ImageUnit(const ReportInput& in) { return model::ImageUnit(in.result.rig.layout); }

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

namespace {

// What the structure is judged against, one axis each: each joint's reading,
// the tip's distance from the base (at the estimate), and each measured
// tip's distance from its image's principal point. An axis holds series,
// each an x and the residual it is judged by: for a joint and the distance
// the residual's image coordinates (u left, v left, u right, v right, the 2-D
// ones), all at the sample's x; for the image's centre each camera's
// residual along the ray from the principal point, which a lens's radial
// distortion left out of the model grows along.
struct Series {
  std::vector<double> x, y;
  cv::Scalar colour;
  bool secondary = false;  // a v coordinate: its binned means drawn in the accent colour
};
struct StructureAxis {
  std::string name, title, label;  // "joint 3" (its plot's title too), "reading (rad)"
  std::vector<Series> series;
};

std::vector<StructureAxis> StructureAxes(const ReportInput& in, const Residuals& res) {
  const model::RigLayout& layout = in.result.rig.layout;
  const model::LoopModel model(layout);
  const Eigen::VectorXd p = in.result.rig.params.Values();
  std::vector<int> coords{0};
  if (layout.left.dimensions == 2) coords.push_back(1);
  coords.push_back(2);
  if (layout.right.dimensions == 2) coords.push_back(3);
  const auto by_coordinate = [&](std::string name, std::string title, std::string label, const std::vector<double>& x) {
    StructureAxis axis{std::move(name), std::move(title), std::move(label), {}};
    for (int c : coords) {
      Series s{x, {}, c < 2 ? kLeft : kRight, c % 2 == 1};
      for (const Eigen::Vector4d& r : res.per_sample) s.y.push_back(r[c]);
      axis.series.push_back(std::move(s));
    }
    return axis;
  };
  std::vector<StructureAxis> axes;
  for (int j = 0; j < layout.NumJoints(); ++j) {
    std::vector<double> x;
    for (const model::Sample& s : in.samples) x.push_back(s.readings[j]);
    const std::string name = "joint " + std::to_string(j + 1);
    axes.push_back(by_coordinate(name, name, "reading (rad)", x));
  }
  std::vector<double> reach;
  for (const model::Sample& s : in.samples) reach.push_back(model.PredictSample(p.data(), s).tip_in_base.norm());
  axes.push_back(by_coordinate("distance from the base", "distance", "tip from the base (" + in.unit + ")", reach));
  StructureAxis centre{kImageCentre, "image radius", "from the principal point (" + ImageUnit(in) + ")", {}};
  for (const bool left : {true, false}) {
    const Eigen::VectorXd k = model::CameraIntrinsics(in.result.rig, left ? "left" : "right");
    const bool two_d = (left ? layout.left : layout.right).dimensions == 2;
    Series s{{}, {}, left ? kLeft : kRight, false};
    for (size_t i = 0; i < in.samples.size(); ++i) {
      const model::Sample& m = in.samples[i];
      const Eigen::Vector2d d(left ? m.u_left : m.u_right, two_d ? (left ? m.v_left : m.v_right) : -k[model::kVOff]);
      const Eigen::Vector2d ray = d + Eigen::Vector2d(k[model::kUOff], k[model::kVOff]);
      const Eigen::Vector2d r = left ? res.per_sample[i].head<2>() : res.per_sample[i].tail<2>();
      s.x.push_back(ray.norm());
      s.y.push_back(ray.norm() > 0 ? r.dot(ray) / ray.norm() : 0);
    }
    centre.series.push_back(std::move(s));
  }
  axes.push_back(std::move(centre));
  return axes;
}

// The samples in kStructureBins equal-count bins of `x`: each sample's bin.
std::vector<int> Bins(const std::vector<double>& x) {
  std::vector<int> order(x.size()), bin(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return x[a] < x[b]; });
  for (size_t k = 0; k < order.size(); ++k) bin[order[k]] = static_cast<int>(k * kStructureBins / order.size());
  return bin;
}

}  // namespace

std::vector<StructureScore> ResidualStructure(const ReportInput& in, const Residuals& res) {
  std::vector<StructureScore> out;
  const size_t n = res.per_sample.size();
  if (n < 4 * kStructureBins) return out;
  for (const StructureAxis& axis : StructureAxes(in, res)) {
    double total = 0, between = 0;
    for (const Series& s : axis.series) {
      const std::vector<int> bin = Bins(s.x);
      double mean = 0;
      std::vector<double> sum(kStructureBins, 0), count(kStructureBins, 0);
      for (size_t i = 0; i < n; ++i) mean += s.y[i], sum[bin[i]] += s.y[i], ++count[bin[i]];
      mean /= n;
      for (size_t i = 0; i < n; ++i) total += (s.y[i] - mean) * (s.y[i] - mean);
      for (int b = 0; b < kStructureBins; ++b)
        if (count[b] > 0) between += count[b] * (sum[b] / count[b] - mean) * (sum[b] / count[b] - mean);
    }
    if (total > 0) out.push_back({axis.name, between / total, (kStructureBins - 1.0) / n});
  }
  return out;
}

std::string StructureLine(const std::vector<StructureScore>& scores) {
  if (scores.empty()) return "";
  const auto top = std::max_element(scores.begin(), scores.end(),
                                    [](const StructureScore& a, const StructureScore& b) { return a.explained < b.explained; });
  std::ostringstream out;
  out << "the residuals' means over " << kStructureBins << " bins of " << top->what << " explain "
      << FormatNumber(100 * top->explained, 2) << " % of their variance, against " << FormatNumber(100 * top->by_chance, 2)
      << " % from noise alone";
  if (!(top->explained > 5 * top->by_chance))
    out << ": no structure beyond noise";
  else if (top->what == kImageCentre)
    out << ": an effect the model lacks that grows from the image's centre outward, as a lens's radial distortion "
           "does (free k1 and k2 of the camera's model, or a model that bends more)";
  else
    out << ": an effect the model lacks that depends on where the arm is";
  out << " (";
  for (size_t i = 0; i < scores.size(); ++i)
    out << (i ? ", " : "") << scores[i].what << " " << FormatNumber(100 * scores[i].explained, 2) << " %";
  out << ")";
  return out.str();
}

cv::Mat StructurePlot(const ReportInput& in, const Residuals& res) {
  const std::vector<StructureAxis> axes = StructureAxes(in, res);
  const std::vector<StructureScore> scores = ResidualStructure(in, res);
  double top = 1e-12;
  for (const StructureAxis& axis : axes)
    for (const Series& s : axis.series)
      for (double y : s.y) top = std::max(top, std::abs(y));
  const int columns = 3, rows = (static_cast<int>(axes.size()) + columns - 1) / columns;
  cv::Mat sheet(rows * 230, columns * 330, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t a = 0; a < axes.size(); ++a) {
    const StructureAxis& axis = axes[a];
    std::string title = axis.title;
    for (const StructureScore& s : scores)
      if (s.what == axis.name) title += ": bins explain " + FormatNumber(100 * s.explained, 2) + " %";
    Plot plot(330, 230, title, 55, 45);
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Series& s : axis.series)
      for (double x : s.x) lo = std::min(lo, x), hi = std::max(hi, x);
    if (!(lo <= hi)) return sheet;
    plot.X(lo, hi, axis.label);
    plot.Y(-top * 1.05, top * 1.05, ImageUnit(in));
    plot.Axes();
    for (const Series& s : axis.series) {
      const std::vector<int> bin = Bins(s.x);
      std::vector<double> sum(kStructureBins, 0), x(kStructureBins, 0), count(kStructureBins, 0);
      for (size_t i = 0; i < s.x.size(); ++i) {
        cv::circle(plot.img, plot.At(s.x[i], s.y[i]), 1, s.colour, cv::FILLED);
        sum[bin[i]] += s.y[i], x[bin[i]] += s.x[i], ++count[bin[i]];
      }
      cv::Point last(-1, -1);
      for (int b = 0; b < kStructureBins; ++b) {
        if (count[b] == 0) continue;
        const cv::Point p = plot.At(x[b] / count[b], sum[b] / count[b]);
        if (last.x >= 0) cv::line(plot.img, last, p, s.secondary ? kAccent : s.colour, 2, cv::LINE_AA);
        last = p;
      }
    }
    if (a == 0) plot.Legend({{"u left", kLeft}, {"u right", kRight}, {"v: bins", kAccent}});
    if (a + 1 == axes.size()) plot.Legend({{"left, along the ray", kLeft}, {"right", kRight}});
    plot.img.copyTo(sheet(cv::Rect(static_cast<int>(a % columns) * 330, static_cast<int>(a / columns) * 230, 330, 230)));
  }
  return sheet;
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
      const double z = model::ParameterDifference(r.rig.params[i].name, in.truth->params[i].value, r.rig.params[i].value) / sd;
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

}  // namespace autocal::app
