#include "live/online.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "base/numbers.h"

namespace autocal::live {

OnlineCalibration::OnlineCalibration(const model::Rig& start, const solver::CalibrationOptions& options,
                                     const LiveStop& stop)
    : start_(start), options_(options), stop_(stop) {
  options_.reject_outliers = false;
  free_count_ = start.params.NumFree();
  rows_ = start.layout.left.dimensions + start.layout.right.dimensions;
}

void OnlineCalibration::Resume(const std::vector<model::Sample>& samples) {
  samples_.insert(samples_.end(), samples.begin(), samples.end());
}

void OnlineCalibration::Add(model::Sample sample, bool moving) {
  sample.weight = model::WeightOf(sample, sigma_ref_);
  samples_.push_back(sample);
  if (moving) {
    if (incremental_ && incremental_->Moved() <= 1) incremental_->Add(sample);
    return;
  }
  if (incremental_ && incremental_->Moved() <= 1 && incremental_->Add(sample)) {
    estimate_ = incremental_->Estimate();
    covariance_ = incremental_->Covariance();
    sigma_ = incremental_->Sigma();
    usable_ = covariance_.allFinite();
    tip_ = solver::TipUncertaintyOf(estimate_, start_.params.FreeIndices(), covariance_, samples_, 256);
  } else if (static_cast<long>(samples_.size()) * rows_ > free_count_) {
    Solve();
  }
}

void OnlineCalibration::Solve() {
  sigma_ref_ = model::WeightBySigma(&samples_);
  const solver::CalibrationResult r = solver::Calibrate(start_, samples_, options_);
  usable_ = r.IsSolutionUsable();
  incremental_.reset();
  if (!usable_) return;
  start_ = r.rig;
  estimate_ = r.rig, covariance_ = r.covariance, sigma_ = r.image_sigma;
  tip_ = r.tip_uncertainty;
  incremental_ = std::make_unique<solver::IncrementalCalibration>(r);
}

bool OnlineCalibration::Redundant() const {
  const long residuals = static_cast<long>(samples_.size()) * rows_;
  return residuals >= 2 * free_count_ && residuals - free_count_ >= 50;
}

bool OnlineCalibration::TargetMet() const {
  return usable_ && Redundant() && tip_.valid && tip_.median <= stop_.tip_std;
}

std::string OnlineCalibration::StatusLine(int configurations, double elapsed, const std::string& unit) const {
  std::ostringstream line;
  const long residuals = static_cast<long>(samples_.size()) * rows_;
  if (!usable_) {
    line << ": " << (residuals > free_count_ ? "not yet identifiable" : "too few samples to solve yet");
    return line.str();
  }
  const std::vector<int> free = estimate_.params.FreeIndices();
  double worst = 0;
  std::string worst_name;
  for (size_t c = 0; c < free.size(); ++c)
    if (std::sqrt(covariance_(c, c)) > worst) worst = std::sqrt(covariance_(c, c)), worst_name = estimate_.params[free[c]].name;
  const double tip = tip_.median;
  const double per_config = elapsed / std::max(1, configurations);
  // The tip σ falls as 1/√N: the samples still needed at this rate.
  const double needed = tip > stop_.tip_std && stop_.tip_std > 0
                            ? samples_.size() * (tip / stop_.tip_std) * (tip / stop_.tip_std)
                            : samples_.size();
  const double left_configs =
      std::min<double>(stop_.max_configurations - configurations, std::max(0.0, needed - samples_.size()));
  const double m = static_cast<double>(residuals);
  const double rms = sigma_ * std::sqrt(std::max(0.0, m - free_count_) / m);  // σ̂ = sqrt(Σr²/(m − n))
  line << ": RMS " << FormatNumber(rms, 3) << " px, σ̂ " << FormatNumber(sigma_, 3) << " px, worst std "
       << FormatNumber(worst, 3) << " (" << worst_name << "), tip σ " << solver::TipLength(tip, unit)
       << " (target " << solver::TipLength(stop_.tip_std, unit) << ")";
  if (!Redundant()) {
    line << ", σ̂ not yet reliable (" << residuals << " residuals for " << free_count_ << " parameters)";
  } else if (tip <= stop_.tip_std) {
    line << ", target reached";
  } else if (configurations >= stop_.max_configurations) {
    line << ", all " << stop_.max_configurations << " configurations (max_configurations) visited";
  } else {
    const double to_go = std::min(left_configs * per_config, stop_.max_time - elapsed);
    line << ", about "
         << (to_go >= 120 ? FormatNumber(to_go / 60, 2) + " min" : FormatNumber(std::max(1.0, std::ceil(to_go)), 3) + " s")
         << " to go";
  }
  return line.str();
}

}  // namespace autocal::live
