#include "solver/validation.h"

#include "base/numbers.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <sstream>

#include <Eigen/Dense>

#include "model/camera.h"
#include "model/camera_pose.h"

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
    if (!model::Project(layout.left.model, kl, left * x, &uv, &d)) return false;
    r.head<2>() = uv - Eigen::Vector2d(sample.u_left, sample.v_left);
    J.topRows<2>() = d * left.linear();
    if (!model::Project(layout.right.model, kr, right * x, &uv, &d)) return false;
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

namespace {

// Why a fold's fit is not usable, for a person. Without its samples the data
// may determine a direction only weakly (running out of iterations along it)
// or not at all: that is a weak direction to name, not a failure to carry
// over.
std::string FoldFailure(const CalibrationResult& r) {
  std::string said = r.message;
  if (!said.empty() && said.back() == '.') said.pop_back();
  switch (r.status) {
    case Status::kMaxIterations:
      return "its fit ran out of iterations, the sign of a direction its samples determine only weakly (" + said + ")";
    case Status::kUnidentifiable:
      return "without the held-out samples the free parameters are not all determined: " + said;
    default:
      return std::string("its fit is ") + StatusNames()(r.status) + ": " + said;
  }
}

// The folds of leave-one-group-out: one per distinct label, in order of
// first appearance. False (with out->message) when no group can be left out
// or the largest leaves too few residuals.
bool GroupFolds(const std::vector<std::string>& groups, int n, int per_sample, int free, const ValidationOptions& v,
                ValidationResult* out, std::vector<int>* fold_of) {
  out->group_by = v.group_by.empty() ? "group" : v.group_by;
  for (int i = 0; i < n; ++i) {
    const std::string& label = groups[i];
    auto it = std::find_if(out->groups.begin(), out->groups.end(), [&](const GroupScore& g) { return g.label == label; });
    if (it == out->groups.end()) {
      GroupScore g;
      g.label = label;
      it = out->groups.insert(out->groups.end(), g);
    }
    (*fold_of)[i] = static_cast<int>(it - out->groups.begin());
    ++it->samples;
  }
  if (out->groups.size() < 2) {
    out->message = "not validated: every sample has the same " + out->group_by + " ('" +
                   (out->groups.empty() ? std::string() : out->groups[0].label) +
                   "'), so no group can be left out; group by another column or use k-fold.";
    return false;
  }
  int largest = 0;
  for (const GroupScore& g : out->groups) largest = std::max(largest, g.samples);
  if ((n - largest) * per_sample <= free) {
    std::ostringstream m;
    m << "not validated: leaving out the largest " << out->group_by << " leaves " << n - largest << " samples, "
      << (n - largest) * per_sample << " residuals, for " << free << " free parameters.";
    out->message = m.str();
    return false;
  }
  return true;
}

// The folds of k-fold: the samples shuffled by the seed and dealt out. False
// (with out->message) when there are too few samples.
bool KFolds(int n, int per_sample, int free, const ValidationOptions& v, ValidationResult* out,
            std::vector<int>* fold_of) {
  if (v.folds < 2) {
    out->message = "validation is off (validation.folds < 2).";
    return false;
  }
  if (v.folds > n) {
    out->message = "not validated: " + std::to_string(n) + " samples cannot fill " + std::to_string(v.folds) + " folds.";
    return false;
  }
  // Each fold's training set must still over-determine the free parameters.
  const int train = n - (n + v.folds - 1) / v.folds;
  if (train * per_sample <= free) {
    std::ostringstream m;
    m << "not validated: " << n << " samples are too few for " << v.folds << " folds (each fit would keep " << train
      << " samples, " << train * per_sample << " residuals, for " << free << " free parameters).";
    out->message = m.str();
    return false;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937 rng(v.seed);
  std::shuffle(order.begin(), order.end(), rng);
  for (int i = 0; i < n; ++i) (*fold_of)[order[i]] = i % v.folds;
  return true;
}

// A group's samples fitted with everything of `fitted` held but the two
// fixed cameras' poses (their priors dropped): the group's image RMS then
// and each camera's move. Left untried (NaN) with fewer residuals than
// twice the twelve pose parameters.
void Relocalise(const model::Rig& fitted, const std::vector<model::Sample>& samples, const CalibrationOptions& options,
                GroupScore* g) {
  const int per_sample = fitted.layout.left.dimensions + fitted.layout.right.dimensions;
  if (!fitted.layout.fixed_cameras || static_cast<int>(samples.size()) * per_sample < 2 * 12) return;
  model::Rig rig = fitted;
  for (int i = 0; i < rig.params.size(); ++i) rig.params[i].free = false, rig.params[i].prior_sigma = 0;
  for (const char* camera : {"left", "right"})
    for (const std::string& name : model::PoseParameterNames(camera)) rig.params[rig.params.Find(name)].free = true;
  CalibrationOptions o = options;
  o.reject_outliers = false;
  const CalibrationResult r = Calibrate(rig, samples, o);
  if (!r.IsSolutionUsable()) return;
  g->relocalised_rms = r.image_rms;
  const model::LoopModel model(fitted.layout);
  const Eigen::VectorXd before = fitted.params.Values(), after = r.rig.params.Values();
  const Eigen::VectorXd readings = Eigen::VectorXd::Zero(fitted.layout.NumReadings());
  g->camera_moved[0] = (model.BaseFromLeft(after.data(), readings.data()).translation() -
                        model.BaseFromLeft(before.data(), readings.data()).translation()).norm();
  g->camera_moved[1] = (model.BaseFromRight(after.data(), readings.data()).translation() -
                        model.BaseFromRight(before.data(), readings.data()).translation()).norm();
  std::vector<double> tips;
  for (const model::Sample& s : samples) {
    const Eigen::Vector3d tip = model.PredictSample(after.data(), s).tip_in_base;
    Eigen::Vector3d x;
    if (Triangulate(model, after.data(), s, tip, &x)) tips.push_back((x - tip).norm());
  }
  g->relocalised_tip = Median(tips);
}

// The held-out errors, over every fold and per group: weighted squared
// image residuals and triangulated tip errors.
struct Errors {
  std::vector<double> squares, tips;
  std::vector<std::vector<double>> group_squares, group_tips;
};

// Each fold fitted without its samples, from the full fit's rig, and its
// samples predicted.
Errors PredictFolds(const CalibrationResult& full, const std::vector<model::Sample>& samples,
                    const CalibrationOptions& options, const std::vector<int>& fold_of, bool grouped,
                    ValidationResult* out) {
  const int n = static_cast<int>(samples.size());
  const bool planar = full.rig.layout.left.dimensions + full.rig.layout.right.dimensions == 2;  // no v
  const model::LoopModel model(full.rig.layout);
  CalibrationOptions o = options;
  o.reject_outliers = false;
  Errors e;
  e.group_squares.resize(out->groups.size()), e.group_tips.resize(out->groups.size());
  for (int f = 0; f < out->folds; ++f) {
    std::vector<model::Sample> fit;
    std::vector<int> held;
    for (int i = 0; i < n; ++i) (fold_of[i] == f ? held.push_back(i) : fit.push_back(samples[i]));
    const CalibrationResult r = Calibrate(full.rig, fit, o);
    if (!r.IsSolutionUsable()) {
      ++out->failed_folds;
      if (grouped) {
        out->groups[f].failed = true;
        out->groups[f].failure = r.status == Status::kMaxIterations    ? "its fit ran out of iterations"
                                 : r.status == Status::kUnidentifiable ? "the others leave parameters undetermined"
                                                                       : std::string("its fit is ") + StatusNames()(r.status);
      }
      out->fold_failures.push_back(
          (grouped ? out->group_by + " '" + out->groups[f].label + "'" : "fold " + std::to_string(f + 1)) + ": " +
          FoldFailure(r));
      continue;
    }
    std::vector<model::Sample> held_samples;
    if (grouped) {
      for (int i : held) held_samples.push_back(samples[i]);
      const double sigma = r.residual == model::ResidualKind::kImage ? r.sigma : 0.0;
      out->groups[f].tip_without =
          TipUncertaintyOf(r.rig, r.free, r.covariance, held_samples, 4096, sigma, options.weak_tip_ratio);
    }
    const Eigen::VectorXd params = r.rig.params.Values();
    for (int i : held) {
      const model::Sample& s = samples[i];
      const model::Prediction p = model.PredictSample(params.data(), s);
      HeldOut h;
      h.sample = i;
      h.fold = f;
      h.residual << p.uv_left[0] - s.u_left, planar ? 0 : p.uv_left[1] - s.v_left, p.uv_right[0] - s.u_right,
          planar ? 0 : p.uv_right[1] - s.v_right;
      // Weighted like the fit's residuals (σ̂ is in pixels of a typical
      // sample: model::WeightBySigma), so the two compare.
      for (int k = 0; k < 4; ++k)
        if (!planar || k % 2 == 0) {
          e.squares.push_back(s.weight * s.weight * h.residual[k] * h.residual[k]);
          if (grouped) e.group_squares[f].push_back(e.squares.back());
        }
      Eigen::Vector3d x;
      if (Triangulate(model, params.data(), s, p.tip_in_base, &x)) {
        h.tip_error = (x - p.tip_in_base).norm();
        e.tips.push_back(h.tip_error);
        if (grouped) e.group_tips[f].push_back(h.tip_error);
      }
      out->held_out.push_back(h);
    }
    if (grouped && !held.empty()) {
      Eigen::Vector4d sum = Eigen::Vector4d::Zero();
      double squares = 0;
      for (size_t k = out->held_out.size() - held.size(); k < out->held_out.size(); ++k)
        sum += out->held_out[k].residual, squares += out->held_out[k].residual.squaredNorm();
      GroupScore& g = out->groups[f];
      g.mean_residual = sum / static_cast<double>(held.size());
      g.offset_share = squares > 0 ? held.size() * g.mean_residual.squaredNorm() / squares : NAN;
      if (g.offset_share >= 0.5) {
        Relocalise(r.rig, held_samples, o, &g);
        g.sigma_without = r.image_sigma;
      }
    }
  }
  std::sort(out->held_out.begin(), out->held_out.end(),
            [](const HeldOut& a, const HeldOut& b) { return a.sample < b.sample; });
  return e;
}

double Rms(const std::vector<double>& squares) {
  return squares.empty() ? NAN : std::sqrt(std::accumulate(squares.begin(), squares.end(), 0.0) / squares.size());
}

// The figures and verdicts from the errors; the worst group that was fitted
// (null without groups).
const GroupScore* Score(const Errors& e, const ValidationOptions& v, ValidationResult* out) {
  if (!e.squares.empty()) out->rms_px = Rms(e.squares);
  if (!e.tips.empty()) {
    std::vector<double> tips = e.tips;
    std::sort(tips.begin(), tips.end());
    out->median_tip = Median(tips);
    out->p95_tip = tips[static_cast<size_t>(std::ceil(0.95 * tips.size())) - 1];
  }
  out->error_within = std::isfinite(out->rms_px) && out->rms_px <= v.generalise_ratio * out->fit_sigma;
  const GroupScore* worst = nullptr;
  for (size_t g = 0; g < out->groups.size(); ++g) {
    GroupScore& score = out->groups[g];
    if (!e.group_squares[g].empty()) score.rms_px = Rms(e.group_squares[g]);
    score.median_tip = Median(e.group_tips[g]);
    score.generalises =
        !score.failed && std::isfinite(score.rms_px) && score.rms_px <= v.generalise_ratio * out->fit_sigma;
    if (!score.failed && !score.generalises) out->error_within = false;
    if (!score.failed && (!worst || score.rms_px > worst->rms_px)) worst = &score;
  }
  out->generalises = out->error_within && out->failed_folds == 0;
  return worst;
}

// What a group's held-out residuals share: their mean and its part of them.
std::string OffsetSentence(const GroupScore& g, const ValidationResult& out, const ValidationOptions& v,
                           const std::string& unit, const std::string& length_unit) {
  std::ostringstream m;
  const std::string& group_by = out.group_by;
  const Eigen::Vector4d& r = g.mean_residual;
  m << "have a mean of (" << FormatNumber(r[0], 3) << ", " << FormatNumber(r[1], 3) << ") " << unit << " left and ("
    << FormatNumber(r[2], 3) << ", " << FormatNumber(r[3], 3) << ") right (u, v), " << FormatNumber(100 * g.offset_share, 2)
    << " % of their square";
  if (g.offset_share >= 0.5 && std::isfinite(g.relocalised_rms)) {
    m << ": it is off as a whole. With only the cameras' poses refitted to it (the rest as the others fit it), it "
      << "fits at " << FormatNumber(g.relocalised_rms, 3) << " " << unit << " against the σ̂ of the fit without it, "
      << FormatNumber(g.sigma_without, 3) << ", the cameras " << TipLength(g.camera_moved[0], length_unit)
      << " (left) and " << TipLength(g.camera_moved[1], length_unit) << " (right) from where the others put them";
    if (std::isfinite(g.relocalised_tip))
      m << ", and the arm's tip " << TipLength(g.relocalised_tip, length_unit)
        << " (median) from the one its images triangulate, against " << TipLength(g.median_tip, length_unit)
        << " before";
    if (g.relocalised_rms <= v.generalise_ratio * g.sigma_without)
      m << ": the cameras or the robot's base moved between this " << group_by << " and the others (or the arm was "
        << "pushed there as a whole, as a contact would): calibrate from the " << group_by << "s of one placement";
    else
      m << ": more differs than where the cameras stood — it lies where the model lacks something that depends on "
           "where the arm is (the report's residual structure), or the arm was pushed there";
  } else if (g.offset_share >= 0.5) {
    m << ": it is off as a whole, so the data disagree between one " << group_by << " and the others — the cameras "
      << "or the robot moved between them, or it lies where the model lacks something that depends on where the arm "
         "is (the report's residual structure)";
  } else
    m << ": its error varies within it, an effect that depends on where the arm is which the model lacks (the "
         "report's residual structure)";
  return m.str();
}

// The verdict's sentence: the error against σ̂, the worst group, whether it
// generalises and which folds could not be predicted.
std::string Describe(const ValidationResult& out, const ValidationOptions& v, const GroupScore* worst, bool grouped,
                     bool predicted, const std::string& unit, const std::string& length_unit) {
  std::ostringstream m;
  m.precision(3);
  if (grouped)
    m << "leave-one-" << out.group_by << "-out validation (" << out.folds << " groups): held-out prediction error "
      << out.rms_px << " " << unit << " RMS against the fit's σ̂ " << out.fit_sigma << " " << unit;
  else
    m << v.folds << "-fold validation: held-out prediction error " << out.rms_px << " " << unit
      << " RMS against the fit's σ̂ " << out.fit_sigma << " " << unit;
  if (worst) m << "; worst " << out.group_by << " '" << worst->label << "' " << worst->rms_px << " " << unit;
  std::ostringstream ratio;
  ratio << v.generalise_ratio;
  const std::string limit = "generalise_ratio " + ratio.str() + " × σ̂";
  if (out.generalises) {
    m << ", within " << limit << ": the calibration generalises.";
  } else if (!predicted) {
    m << ": nothing was predicted.";
  } else if (!out.error_within) {
    m << ": the calibration does NOT generalise: the held-out error";
    if (worst && !(out.rms_px > v.generalise_ratio * out.fit_sigma))
      m << " of " << out.group_by << " '" << worst->label << "'";
    m << " is over " << limit << ".";
    const std::string why = worst ? WeakTipSentence(worst->tip_without, length_unit) : "";
    if (!why.empty())
      m << " Why " << out.group_by << " '" << worst->label << "' is not predicted: by the fit without it, " << why;
    else if (worst && std::isfinite(worst->offset_share))
      m << " Why " << out.group_by << " '" << worst->label << "' is not predicted: the fit without it leaves no weak "
        << "direction there, and its held-out residuals " << OffsetSentence(*worst, out, v, unit, length_unit) << ".";
  } else {
    m << ", within " << limit << ".";
  }
  if (out.failed_folds) {
    m << " Not validated in full: " << out.failed_folds << " of " << out.folds << (grouped ? " groups" : " folds")
      << " could not be predicted, because the fit without them gave no usable calibration (";
    for (size_t k = 0; k < out.fold_failures.size(); ++k) m << (k ? "; " : "") << out.fold_failures[k];
    m << ").";
  }
  return m.str();
}

}  // namespace

ValidationResult CrossValidate(const CalibrationResult& full, const std::vector<model::Sample>& samples,
                               const CalibrationOptions& options, const ValidationOptions& v,
                               const std::vector<std::string>* groups, const std::string& length_unit) {
  ValidationResult out;
  out.fit_sigma = full.image_sigma;  // image space, like the held-out error, whatever residual was solved
  const int n = static_cast<int>(samples.size());
  const int free = static_cast<int>(full.free.size());
  const int per_sample = full.rig.layout.left.dimensions + full.rig.layout.right.dimensions;
  std::vector<int> fold_of(n);  // the fold sample i is held out in
  if (groups ? !GroupFolds(*groups, n, per_sample, free, v, &out, &fold_of)
             : !KFolds(n, per_sample, free, v, &out, &fold_of))
    return out;
  out.ran = true;
  out.folds = groups ? static_cast<int>(out.groups.size()) : v.folds;
  const Errors errors = PredictFolds(full, samples, options, fold_of, groups != nullptr, &out);
  const GroupScore* worst = Score(errors, v, &out);
  out.message = Describe(out, v, worst, groups != nullptr, !errors.squares.empty(), model::ImageUnit(full.rig.layout),
                         length_unit);
  return out;
}

}  // namespace autocal::solver
