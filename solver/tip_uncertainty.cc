#include "solver/tip_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "base/numbers.h"
#include "model/camera.h"

namespace autocal::solver {
namespace {

using TipJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>;

// What one stereo view of P at readings q says about P: AᵀA with A the
// image coordinates' derivative with respect to P in the base frame, so that
// σ²(AᵀA)⁻¹ is the covariance of P triangulated from those images alone.
// False when a camera does not see P.
bool ViewInformation(const model::Rig& rig, const model::LoopModel& model, const Eigen::VectorXd& values,
                     const Eigen::VectorXd& q, int point, Eigen::Matrix3d* information) {
  const Eigen::Vector3d P = model.Tip(values.data(), q.data(), nullptr, nullptr, 0, point);
  information->setZero();
  for (const bool left : {true, false}) {
    const Eigen::Isometry3d base_from_camera =
        left ? model.BaseFromLeft(values.data(), q.data()) : model.BaseFromRight(values.data(), q.data());
    const int k = rig.params.CameraIndex(left ? "left" : "right", model::kF);
    const model::CameraLayout& camera = left ? rig.layout.left : rig.layout.right;
    Eigen::Vector2d uv;
    model::CameraJacobianPoint d;
    if (!model::Project(camera.model, values.data() + k, base_from_camera.inverse() * P, &uv, &d)) return false;
    const Eigen::Matrix<double, 2, 3> A = d * base_from_camera.linear().transpose();
    const int rows = camera.dimensions;
    for (int r = 0; r < rows; ++r) *information += A.row(r).transpose() * A.row(r);
  }
  return true;
}

// The information of `extra` configurations added to a covariance's: the
// std of e·P at J_P (arm columns) afterwards. Each configuration counts
// `weight` times, its image rows at σ = sigma.
double StdAfter(const model::LoopModel& model, const Eigen::VectorXd& values, const std::vector<int>& column_of,
                const Eigen::MatrixXd& information, const std::vector<model::Sample>& extra, double weight,
                double sigma, const Eigen::RowVectorXd& tip_row) {
  const int n = static_cast<int>(information.rows());
  const int k = model.ResidualSize(model::ResidualKind::kImage);
  Eigen::MatrixXd A = information;
  Eigen::VectorXd r(k);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(k, n);
  for (const model::Sample& s : extra) {
    J.setZero();
    if (model.Evaluate(model::ResidualKind::kImage, values.data(), s, r.data(), J.data(), column_of.data(), n) !=
        model::EvalStatus::kOk)
      continue;
    A.noalias() += (weight / (sigma * sigma)) * J.transpose() * J;
  }
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
  if (ldlt.info() != Eigen::Success) return NAN;
  const double var = tip_row * ldlt.solve(tip_row.transpose());
  return var > 0 ? std::sqrt(var) : NAN;
}

// Which joint, turned at the samples' configurations, shrinks the std of
// e·P most (see WeakTipDirection::joint).
void TryRemedies(const model::Rig& rig, const std::vector<int>& free, const Eigen::MatrixXd& covariance,
                 const std::vector<model::Sample>& samples, double sigma, const Eigen::RowVectorXd& tip_row,
                 WeakTipDirection* weak) {
  const int n = static_cast<int>(free.size());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(covariance);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return;
  const Eigen::MatrixXd information = ldlt.solve(Eigen::MatrixXd::Identity(n, n));
  const model::LoopModel model(rig.layout);
  const Eigen::VectorXd values = rig.params.Values();
  std::vector<int> column_of(values.size(), -1);
  for (int c = 0; c < n; ++c) column_of[free[c]] = c;
  constexpr double kTurn = 0.3;  // rad
  constexpr int kAt = 64;        // configurations turned, evenly spaced over the samples
  const size_t stride = std::max<size_t>(1, samples.size() / kAt);
  for (int joint = 0; joint < rig.layout.NumJoints(); ++joint) {
    std::vector<model::Sample> extra;
    for (size_t i = 0; i < samples.size(); i += stride)
      for (double sign : {-1.0, 1.0}) {
        const auto [lo, hi] = rig.layout.ArmLimit(rig.layout.TargetArm(samples[i].point), joint);
        model::Sample s;
        s.readings = samples[i].readings;
        s.point = samples[i].point;
        s.readings[joint] = std::clamp(s.readings[joint] + sign * kTurn, lo, hi);
        extra.push_back(s);
      }
    const double weight = static_cast<double>(samples.size()) / static_cast<double>(extra.size());
    const double after = StdAfter(model, values, column_of, information, extra, weight, sigma, tip_row);
    if (std::isfinite(after) && after < 0.99 * weak->std && (weak->joint < 0 || after < weak->std_after)) {
      weak->joint = joint + 1;
      weak->std_after = after;
    }
  }
}

}  // namespace

TipUncertainty TipUncertaintyOf(const model::Rig& rig, const std::vector<int>& free, const Eigen::MatrixXd& covariance,
                                const std::vector<model::Sample>& samples, int max_samples, double image_sigma,
                                double weak_ratio) {
  TipUncertainty out;
  const int n = static_cast<int>(free.size());
  if (covariance.rows() != n || !covariance.allFinite()) return out;
  // Only arm parameters move P in base coordinates: restrict Σ to them.
  const model::LoopModel model(rig.layout);
  const Eigen::VectorXd v = rig.params.Values();
  std::vector<int> column_of(v.size(), -1), arm_cols;
  for (int c = 0; c < n; ++c)
    if (rig.params[free[c]].name.rfind("arm.", 0) == 0 || rig.params[free[c]].name.rfind("point.", 0) == 0) {
      column_of[free[c]] = static_cast<int>(arm_cols.size());
      arm_cols.push_back(c);
    }
  const int na = static_cast<int>(arm_cols.size());
  if (na == 0) return out;
  Eigen::MatrixXd cov(na, na);
  for (int a = 0; a < na; ++a)
    for (int b = 0; b < na; ++b) cov(a, b) = covariance(arm_cols[a], arm_cols[b]);
  TipJacobian J(3, na), worst_J(3, na);
  // The workspace statistic needs no more than a few thousand configurations:
  // evenly spaced ones stand for the rest when m is large.
  const size_t stride = std::max<size_t>(1, samples.size() / std::max(1, max_samples));
  std::vector<double> radius;
  // The weakest direction: where and along which the calibration knows P
  // worst against one stereo view of it, the largest λ of C e = λ V e with V
  // the view's covariance (image-space σ̂ only: V needs it).
  WeakTipDirection& weak = out.weakest;
  double worst = -1;
  for (size_t i = 0; i < samples.size(); i += stride) {
    model.Tip(v.data(), samples[i].readings.data(), J.data(), column_of.data(), na, samples[i].point);
    const Eigen::Matrix3d C = J * cov * J.transpose();
    radius.push_back(std::sqrt(C.trace()));
    Eigen::Matrix3d information;
    if (!(image_sigma > 0) ||
        !ViewInformation(rig, model, v, samples[i].readings, samples[i].point, &information))
      continue;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(information);
    if (!lu.isInvertible()) continue;
    const Eigen::Matrix3d V = image_sigma * image_sigma * lu.inverse();
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> eig(C, V);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()[2] > worst)) continue;
    worst = eig.eigenvalues()[2];
    weak.direction = eig.eigenvectors().col(2).normalized();
    weak.sample = static_cast<int>(i);
    weak.std = std::sqrt(weak.direction.dot(C * weak.direction));
    weak.view_std = std::sqrt(weak.direction.dot(V * weak.direction));
    worst_J = J;
  }
  std::sort(radius.begin(), radius.end());
  if (radius.empty()) return out;
  out.median = radius[radius.size() / 2];
  out.p95 = radius[std::min(radius.size() - 1, radius.size() * 95 / 100)];
  out.max = radius.back();
  out.valid = true;
  if (worst <= 0) return out;
  // The direction, signed so that its largest component is positive.
  Eigen::Index largest;
  weak.direction.cwiseAbs().maxCoeff(&largest);
  if (weak.direction[largest] < 0) weak.direction = -weak.direction;
  weak.ratio = weak.std / weak.view_std;
  weak.weak = weak.ratio >= weak_ratio;
  weak.valid = true;
  // e·P's covariance with every free parameter: eᵀ J_P Σ[arm, ·].
  const Eigen::RowVectorXd along = weak.direction.transpose() * worst_J;  // over the arm columns
  Eigen::RowVectorXd with = Eigen::RowVectorXd::Zero(n);
  for (int a = 0; a < na; ++a) with += along[a] * covariance.row(arm_cols[a]);
  std::vector<std::pair<std::string, double>> members;
  for (int c = 0; c < n; ++c) {
    const double rho = with[c] / (weak.std * std::sqrt(covariance(c, c)));
    const std::string& name = rig.params[free[c]].name;
    if (std::abs(rho) >= 0.5) members.emplace_back(name, rho);
    if ((name.rfind("arm.", 0) == 0 || name.rfind("point.", 0) == 0) && std::abs(rho) > std::abs(weak.fix_rho))
      weak.fix = name, weak.fix_rho = rho;
  }
  std::stable_sort(members.begin(), members.end(),
                   [](const auto& x, const auto& y) { return std::abs(x.second) > std::abs(y.second); });
  if (members.size() > 6) members.resize(6);
  weak.members = std::move(members);
  if (weak.weak) {
    Eigen::RowVectorXd tip_row = Eigen::RowVectorXd::Zero(n);
    for (int a = 0; a < na; ++a) tip_row[arm_cols[a]] = along[a];
    TryRemedies(rig, free, covariance, samples, image_sigma, tip_row, &weak);
  }
  return out;
}

std::string TipLength(double length, const std::string& unit) {
  return unit == "m" ? FormatNumber(length * 1000.0, 3) + " mm" : FormatNumber(length, 3) + " " + unit;
}

std::string WeakTipSentence(const TipUncertainty& tip, const std::string& unit) {
  const WeakTipDirection& w = tip.weakest;
  if (!tip.valid || !w.valid || !w.weak) return "";
  std::ostringstream out;
  out << "the tip is known only to " << TipLength(w.std, unit) << " (1σ) along ("
      << FormatNumber(w.direction.x(), 2) << ", " << FormatNumber(w.direction.y(), 2) << ", "
      << FormatNumber(w.direction.z(), 2) << ") in the base frame at sample " << w.sample + 1 << ", "
      << FormatNumber(w.ratio, 3) << " times worse than one stereo view of it there ("
      << TipLength(w.view_std, unit) << ")";
  if (!w.members.empty()) {
    out << ": ";
    for (size_t i = 0; i < w.members.size(); ++i) {
      const auto& [name, rho] = w.members[i];
      out << (i ? ", " : "") << name << " (ρ " << (rho >= 0 ? "+" : "") << FormatNumber(rho, 2) << ")";
    }
    out << (w.members.size() == 1 ? " moves it without moving the images" : " trade against each other along it");
  }
  std::vector<std::string> remedies;
  if (!w.fix.empty())
    remedies.push_back("fix " + w.fix + " or give it a prior (of the arm's, the most tied to it: ρ " +
                       (w.fix_rho >= 0 ? "+" : "") + FormatNumber(w.fix_rho, 2) + "; rig: prior: {sigma: …})");
  if (w.joint > 0) {
    std::ostringstream visit;
    visit << "visit configurations that turn joint " << w.joint << " (as many again as the samples, turned by 0.3 rad, "
          << "would bring it to " << TipLength(w.std_after, unit) << ")";
    remedies.push_back(visit.str());
  }
  if (!remedies.empty()) {
    out << "; ";
    for (size_t i = 0; i < remedies.size(); ++i) out << (i ? ", or " : "") << remedies[i];
  }
  out << ".";
  return out.str();
}

}  // namespace autocal::solver
