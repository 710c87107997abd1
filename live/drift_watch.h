// `autocal live --watch`: each new settled sample tested against a
// calibrated model (solver/drift.h's χ² on its image residual under the
// model's noise and uncertainty), a drift named by the parameter group whose
// change explains the samples after it best, and the rig recalibrated on
// those samples, after which the watch goes on against the new model.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "base/outcome.h"
#include "live/options.h"
#include "model/loop.h"
#include "model/rig.h"
#include "solver/calibration.h"
#include "solver/drift.h"

namespace autocal::live {

class DriftWatch {
 public:
  // `model` is the result watched (the config's rig with its values and free
  // set), `covariance` its free × free covariance, `sigma` its image σ̂.
  // `recalibrate_after` samples after a drift recalibrate (0: plan.count, as
  // the caller resolves it).
  DriftWatch(const model::Rig& model, const Eigen::MatrixXd& covariance, double sigma, const WatchOptions& options,
             int recalibrate_after, const solver::CalibrationOptions& calibration);

  // What the watch tests and when it ends, for the start of a session.
  std::string Introduction(int dof, const LiveStop& stop) const;

  struct Seen {
    std::string line;           // ": χ² … ≤ threshold" (and " ALARM"), for the sample's status line
    bool recalibrated = false;  // the model was recalibrated on the samples since the drift
  };
  // A new settled sample, the `index`-th of the session's samples (from 1),
  // `elapsed` s into it. Drift events, their explanation and the
  // recalibration are said through `hooks`; a recalibrated result is handed
  // to `publish`, which says where it put it.
  Seen Observe(const model::Sample& sample, int index, double elapsed, const Hooks& hooks,
               const std::function<std::string(const solver::CalibrationResult&)>& publish);

  // The drift epoch: 0, then one more after each drift event (the samples'
  // `recording` column).
  int epoch() const { return epoch_; }
  // "N drift(s), M lone outlier(s), K samples within the model's noise".
  std::string Summary(int samples) const;

 private:
  WatchOptions o_;
  int recalibrate_after_;
  solver::CalibrationOptions calibration_;
  model::Rig model_;
  std::unique_ptr<solver::DriftMonitor> monitor_;
  solver::DriftDetector detector_;
  std::vector<model::Sample> since_alarm_;
  model::Sample suspect_;
  int first_alarm_ = 0;  // the index of the drift's first alarm
  double suspect_chi2_ = 0;
  bool explained_ = false;
  int epoch_ = 0, alarms_ = 0, outliers_ = 0, undisturbed_ = 0;
};

}  // namespace autocal::live
