// The report's figures and plots (report_plots.cc), private to app/: the
// residuals as the report shows them, and one function per plot.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "app/report.h"

namespace autocal::app {

// "px", or the image unit of one-dimensional cameras.
std::string ImageUnit(const ReportInput& in);

struct Residuals {
  std::vector<Eigen::Vector4d> per_sample;  // u_left v_left u_right v_right, predicted − measured
  // Every coordinate's residual standardised by what the fit says it should
  // be: r / (σ̂·√(1 − h)), the row's weight included and h its leverage
  // (the hat matrix's diagonal, Σh = n): a fit absorbs n of the N residuals'
  // spread, most from the rows with few like them. N(0, 1) when the noise
  // model holds. Empty when the fit has no σ̂.
  std::vector<double> standardised;
};
Residuals ComputeResiduals(const ReportInput& in);

// What the histogram's shape says, for its caption.
std::string HistogramVerdict(const Residuals& res);
// The cells of the planner's grid that hold a measured tip, per camera.
std::array<int, 2> CoveredCells(const ReportInput& in);

// Structure in the residuals: against each joint's reading and against the
// tip's distance from the base, the share of the residuals' variance that
// their means over kStructureBins equal-count bins of it explain (pooled
// over the image coordinates), and what noise alone would give, (bins − 1)/N.
// A share well above chance is an effect the model lacks that depends on
// where the arm is (compliance under gravity, a joint's error that repeats
// with its angle), not noise. The last axis, kImageCentre, bins each
// camera's residual along the ray from its principal point by the measured
// tip's distance from it: a lens's radial distortion that the camera's model
// leaves out (or bends too little) shows there.
constexpr int kStructureBins = 8;
inline constexpr char kImageCentre[] = "distance from the image's centre";
struct StructureScore {
  std::string what;       // "joint 3", "distance from the base", kImageCentre
  double explained = 0;   // 0..1
  double by_chance = 0;
};
std::vector<StructureScore> ResidualStructure(const ReportInput& in, const Residuals& res);
// The share above in a sentence: the largest, against chance.
std::string StructureLine(const std::vector<StructureScore>& scores);

cv::Mat ResidualPlot(const ReportInput& in, const Residuals& res);
// The residuals against each joint's reading, the distance from the base and
// from the image's centre, with their binned means: what ResidualStructure
// scores.
cv::Mat StructurePlot(const ReportInput& in, const Residuals& res);
cv::Mat HistogramPlot(const ReportInput& in, const Residuals& res);
cv::Mat CostPlot(const ReportInput& in);
cv::Mat ParameterPlot(const ReportInput& in);
cv::Mat SingularPlot(const ReportInput& in);
cv::Mat CoveragePlot(const ReportInput& in);
cv::Mat ThumbnailSheet(const std::vector<Thumbnail>& thumbs);

}  // namespace autocal::app
