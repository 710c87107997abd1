#include "solver/validation.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include <Eigen/Dense>

#include "model/camera.h"

namespace autocal::solver {

bool Triangulate(const model::LoopModel& model, const double* params, const model::Sample& sample,
                 const Eigen::Vector3d& start, Eigen::Vector3d* point) {
  const model::RigLayout& layout = model.layout();
  if (layout.left.dimensions != 2 || layout.right.dimensions != 2) return false;
  const Eigen::Isometry3d left = model.BaseFromLeft(params, sample.readings.data()).inverse();
  const Eigen::Isometry3d right = model.BaseFromRight(params, sample.readings.data()).inverse();
  const double* kl = params + model.table().CameraIndex("left", model::kF);
  const double* kr = params + model.table().CameraIndex("right", model::kF);
  Eigen::Vector3d x = start;
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix<double, 4, 3> J;
    Eigen::Vector4d r;
    Eigen::Vector2d uv;
    model::CameraJacobianPoint d;
    if (!model::Project(kl, left * x, &uv, &d)) return false;
    r.head<2>() = uv - Eigen::Vector2d(sample.u_left, sample.v_left);
    J.topRows<2>() = d * left.linear();
    if (!model::Project(kr, right * x, &uv, &d)) return false;
    r.tail<2>() = uv - Eigen::Vector2d(sample.u_right, sample.v_right);
    J.bottomRows<2>() = d * right.linear();
    const Eigen::Vector3d step = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
    if (!step.allFinite()) return false;
    x += step;
    if (step.norm() <= 1e-12 * (1 + x.norm())) break;
  }
  *point = x;
  return x.allFinite();
}

bool ValidationOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (folds == 1 || folds < 0) return fail("folds must be 0 (off) or at least 2");
  if (!(generalise_ratio > 0)) return fail("generalise_ratio must be positive");
  return true;
}

ValidationResult CrossValidate(const CalibrationResult& full, const std::vector<model::Sample>& samples,
                               const CalibrationOptions& options, const ValidationOptions& v) {
  ValidationResult out;
  out.fit_sigma = full.image_sigma;  // image space, like the held-out error, whatever residual was solved
  const int n = static_cast<int>(samples.size());
  const int free = static_cast<int>(full.free.size());
  const int per_sample = full.rig.layout.left.dimensions + full.rig.layout.right.dimensions;
  if (v.folds < 2) {
    out.message = "validation is off (validation.folds < 2).";
    return out;
  }
  if (v.folds > n) {
    out.message = "not validated: " + std::to_string(n) + " samples cannot fill " + std::to_string(v.folds) + " folds.";
    return out;
  }
  // Each fold's training set must still over-determine the free parameters.
  const int train = n - (n + v.folds - 1) / v.folds;
  if (train * per_sample <= free) {
    std::ostringstream m;
    m << "not validated: " << n << " samples are too few for " << v.folds << " folds (each fit would keep " << train
      << " samples, " << train * per_sample << " residuals, for " << free << " free parameters).";
    out.message = m.str();
    return out;
  }
  out.ran = true;
  out.folds = v.folds;
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(v.seed);
  std::shuffle(order.begin(), order.end(), rng);
  const model::LoopModel model(full.rig.layout);
  CalibrationOptions o = options;
  o.reject_outliers = false;
  std::vector<double> squares, tips;
  for (int f = 0; f < v.folds; ++f) {
    std::vector<model::Sample> fit;
    std::vector<int> held;
    for (int i = 0; i < n; ++i) (i % v.folds == f ? held.push_back(order[i]) : fit.push_back(samples[order[i]]));
    const CalibrationResult r = Calibrate(full.rig, fit, o);
    if (!r.IsSolutionUsable()) {
      ++out.failed_folds;
      continue;
    }
    const Eigen::VectorXd params = r.rig.params.Values();
    for (int i : held) {
      const model::Sample& s = samples[i];
      const model::Prediction p = model.Predict(params.data(), s.readings);
      HeldOut h;
      h.sample = i;
      h.fold = f;
      const bool planar = per_sample == 2;  // one-dimensional cameras: no v
      h.residual << p.uv_left[0] - s.u_left, planar ? 0 : p.uv_left[1] - s.v_left, p.uv_right[0] - s.u_right,
          planar ? 0 : p.uv_right[1] - s.v_right;
      for (int k = 0; k < 4; ++k)
        if (!planar || k % 2 == 0) squares.push_back(h.residual[k] * h.residual[k]);
      Eigen::Vector3d x;
      if (Triangulate(model, params.data(), s, p.tip_in_base, &x)) {
        h.tip_error = (x - p.tip_in_base).norm();
        tips.push_back(h.tip_error);
      }
      out.held_out.push_back(h);
    }
  }
  std::sort(out.held_out.begin(), out.held_out.end(), [](const HeldOut& a, const HeldOut& b) { return a.sample < b.sample; });
  if (!squares.empty())
    out.rms_px = std::sqrt(std::accumulate(squares.begin(), squares.end(), 0.0) / squares.size());
  if (!tips.empty()) {
    std::sort(tips.begin(), tips.end());
    out.median_tip = tips[tips.size() / 2];
    out.p95_tip = tips[static_cast<size_t>(std::ceil(0.95 * tips.size())) - 1];
  }
  out.generalises = out.failed_folds == 0 && std::isfinite(out.rms_px) && out.rms_px <= v.generalise_ratio * out.fit_sigma;
  std::ostringstream m;
  m.precision(3);
  const std::string unit = model::ImageUnit(full.rig.layout);
  m << v.folds << "-fold validation: held-out prediction error " << out.rms_px << " " << unit
    << " RMS against the fit's σ̂ " << out.fit_sigma << " " << unit;
  if (out.failed_folds) m << "; " << out.failed_folds << " folds did not converge";
  m << (out.generalises ? ": the calibration generalises." : ": the calibration does NOT generalise (held-out error over "
                                                               + std::to_string(v.generalise_ratio).substr(0, 3) + "× σ̂).");
  out.message = m.str();
  return out;
}

}  // namespace autocal::solver
