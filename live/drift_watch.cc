#include "live/drift_watch.h"

#include <sstream>

#include "base/numbers.h"

namespace autocal::live {

DriftWatch::DriftWatch(const model::Rig& model, const Eigen::MatrixXd& covariance, double sigma,
                       const WatchOptions& options, int recalibrate_after,
                       const solver::CalibrationOptions& calibration)
    : o_(options), recalibrate_after_(recalibrate_after), calibration_(calibration), model_(model),
      monitor_(std::make_unique<solver::DriftMonitor>(model, covariance, sigma, options.alarm_probability)) {
  calibration_.reject_outliers = false;
}

std::string DriftWatch::Introduction(int dof, const LiveStop& stop) const {
  return "each new sample's χ² (its image residual against the result's noise and uncertainty, " +
         std::to_string(dof) + " degrees of freedom) is tested against " +
         FormatNumber(solver::ChiSquareQuantile(o_.alarm_probability, dof), 3) + " (p < " +
         FormatNumber(o_.alarm_probability, 2) + ", live.watch.alarm_probability); two in a row beyond it are a "
         "drift, named after " + std::to_string(o_.explain_samples) + " samples and recalibrated after " +
         std::to_string(recalibrate_after_) + ". The watch ends after " + std::to_string(stop.max_configurations) +
         " configurations (live.stop.max_configurations, --max-configurations) or " +
         FormatNumber(stop.max_time, 4) + " s (max_time, --max-time), or at Ctrl-C";
}

DriftWatch::Seen DriftWatch::Observe(const model::Sample& sample, int index, double elapsed, const Hooks& hooks,
                                     const std::function<std::string(const solver::CalibrationResult&)>& publish) {
  Seen seen;
  const solver::DriftTest test = monitor_->Check(sample);
  if (since_alarm_.empty()) {
    switch (detector_.Observe(test)) {
      case solver::DriftDetector::Verdict::kWithin: ++undisturbed_; break;
      case solver::DriftDetector::Verdict::kSuspect: suspect_ = sample; break;
      case solver::DriftDetector::Verdict::kOutlier:
        ++undisturbed_, ++outliers_;
        hooks.Note("live: sample " + std::to_string(index - 1) +
                   " was an outlier: the sample after it is within the model's noise again");
        break;
      case solver::DriftDetector::Verdict::kDrift:
        ++alarms_;
        hooks.Note("live: DRIFT at " + FormatNumber(elapsed, 4) + " s: samples " + std::to_string(index - 1) + " and " +
                   std::to_string(index) + " are beyond the model's noise (χ² " + FormatNumber(suspect_chi2_, 4) +
                   " and " + FormatNumber(test.chi2, 4) + " against " + FormatNumber(test.threshold, 3) + ", p < " +
                   FormatNumber(o_.alarm_probability, 2) + " each)");
        ++epoch_;
        since_alarm_ = {suspect_, sample};
        first_alarm_ = index - 1;
        break;
    }
    suspect_chi2_ = test.chi2;
  } else {
    since_alarm_.push_back(sample);
  }
  if (!since_alarm_.empty()) {
    if (!explained_ && static_cast<int>(since_alarm_.size()) >= o_.explain_samples) {
      explained_ = true;
      const solver::DriftExplanation x = monitor_->Explain(since_alarm_, /*may_start_late=*/true);
      if (x.onset > 0) {
        since_alarm_.erase(since_alarm_.begin());
        hooks.Note("live: sample " + std::to_string(first_alarm_) + " fits the watched model better than the "
                   "change the samples after it show (its frames may straddle the change): the drift begins at "
                   "sample " + std::to_string(first_alarm_ + 1));
      }
      std::ostringstream m;
      m << "live: the drift is best explained by " << x.group << " (";
      for (size_t k = 0; k < x.parameters.size(); ++k)
        m << (k ? ", " : "") << x.parameters[k] << " " << (x.shift[k] >= 0 ? "+" : "") << FormatNumber(x.shift[k], 3);
      m << "; χ² " << FormatNumber(x.chi2_before, 4) << " → " << FormatNumber(x.chi2_after, 4) << ", "
        << FormatNumber(x.size, 3) << " std)";
      if (!x.runner_up.empty())
        m << (x.runner_up_margin < 10 ? "; nearly as well by " : "; next best ") << x.runner_up << " (by "
          << FormatNumber(x.runner_up_margin, 3) << " in the information criterion)";
      hooks.Note(m.str());
    }
    if (static_cast<int>(since_alarm_.size()) >= recalibrate_after_) {
      const solver::CalibrationResult r = solver::Calibrate(model_, since_alarm_, calibration_);
      if (r.IsSolutionUsable()) {
        const std::string where = publish(r);
        hooks.Note("live: recalibrated on the " + std::to_string(since_alarm_.size()) + " samples after the drift" +
                   (where.empty() ? "" : "; new result in " + where));
        model_ = r.rig;
        monitor_ = std::make_unique<solver::DriftMonitor>(r.rig, r.covariance, r.image_sigma, o_.alarm_probability);
        since_alarm_.clear();
        explained_ = false;
        detector_.Reset();
        seen.recalibrated = true;
      } else {
        hooks.Note("live: recalibration after the drift is not usable yet (" + r.message + "); continuing");
      }
    }
  }
  seen.line = ": χ² " + FormatNumber(test.chi2, 3) + (test.alarm ? " > " : " ≤ ") + FormatNumber(test.threshold, 3) +
              (test.alarm ? " ALARM" : "");
  return seen;
}

std::string DriftWatch::Summary(int samples) const {
  return "watched " + std::to_string(samples) + " samples: " + std::to_string(alarms_) + " drift(s), " +
         std::to_string(outliers_) + " lone outlier(s), " + std::to_string(undisturbed_) +
         " samples within the model's noise";
}

}  // namespace autocal::live
