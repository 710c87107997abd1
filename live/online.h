// The live loop's running calibration: every sample so far, weighted as
// `calibrate` weighs them (σ_ref/σ, σ_ref the median sigma at the latest full
// solve), re-solved warm after each settled one, and the stop target.
// Incremental while the estimate stays within a std of where the normal
// equations were linearised (solver/incremental.h, O(n²) however many came
// before), a full warm calibration from the latest estimate otherwise.
// Samples of the moving arm join the incremental solution's equations
// without a solve of their own. Works on samples alone: no robot, no socket.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "live/options.h"
#include "model/loop.h"
#include "model/rig.h"
#include "solver/calibration.h"
#include "solver/incremental.h"

namespace autocal::live {

class OnlineCalibration {
 public:
  // `start` is the nominal rig (the first full solve's start); `options` the
  // solver's (outlier rejection is left off: a sample at a time).
  OnlineCalibration(const model::Rig& start, const solver::CalibrationOptions& options, const LiveStop& stop);

  // Samples of an earlier session, solved with the next settled sample.
  void Resume(const std::vector<model::Sample>& samples);
  // A new sample (its weight set here); a settled one is solved at once.
  void Add(model::Sample sample, bool moving);

  const std::vector<model::Sample>& samples() const { return samples_; }
  bool usable() const { return usable_; }           // the latest solve is
  const model::Rig& estimate() const { return estimate_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }  // free × free
  double sigma() const { return sigma_; }           // image-space σ̂
  const solver::TipUncertainty& tip() const { return tip_; }
  // σ̂ scales every std; with few residuals beyond the free parameters it is
  // itself uncertain (relative std sqrt(2/(N − n))), so the target counts
  // only from twice as many residuals as free parameters and 50 more.
  bool Redundant() const;
  bool TargetMet() const;

  // After a settled sample: ": RMS … px, σ̂ …, worst std …, tip σ … (target
  // …), …", with the time to go at this session's pace (`configurations`
  // visited in `elapsed` s, of stop.max_configurations, within max_time).
  std::string StatusLine(int configurations, double elapsed, const std::string& unit) const;

 private:
  void Solve();
  model::Rig start_;
  solver::CalibrationOptions options_;
  LiveStop stop_;
  int free_count_ = 0, rows_ = 0;
  std::vector<model::Sample> samples_;
  double sigma_ref_ = 0;
  bool usable_ = false;
  model::Rig estimate_;
  Eigen::MatrixXd covariance_;
  double sigma_ = 0;
  solver::TipUncertainty tip_;
  std::unique_ptr<solver::IncrementalCalibration> incremental_;
};

}  // namespace autocal::live
