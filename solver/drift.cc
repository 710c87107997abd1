#include "solver/drift.h"

#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>

#include "base/check.h"

namespace autocal::solver {

double ChiSquareTail(double x, int dof) {
  AUTOCAL_CHECK(dof > 0 && dof % 2 == 0, "dof " << dof);
  if (!(x > 0)) return 1.0;
  // Q(x; 2m) = e^{−x/2} Σ_{i<m} (x/2)^i / i!
  double term = 1, sum = 1;
  for (int i = 1; i < dof / 2; ++i) {
    term *= (x / 2) / i;
    sum += term;
  }
  return std::exp(-x / 2) * sum;
}

double ChiSquareQuantile(double tail, int dof) {
  double lo = 0, hi = 1;
  while (ChiSquareTail(hi, dof) > tail) hi *= 2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareTail(mid, dof) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

DriftMonitor::DriftMonitor(const model::Rig& model, const Eigen::MatrixXd& covariance, double sigma,
                           double alarm_probability)
    : model_(model), loop_(model.layout), covariance_(covariance), sigma_(sigma),
      alarm_probability_(alarm_probability) {
  free_ = model.params.FreeIndices();
  column_of_.assign(model.params.size(), -1);
  for (size_t c = 0; c < free_.size(); ++c) column_of_[free_[c]] = static_cast<int>(c);
  AUTOCAL_CHECK(covariance_.rows() == static_cast<int>(free_.size()), "covariance of size " << covariance_.rows());
}

DriftTest DriftMonitor::Check(const model::Sample& sample) const {
  DriftTest out;
  const int k = loop_.ResidualSize(model::ResidualKind::kImage), n = static_cast<int>(free_.size());
  const Eigen::VectorXd values = model_.params.Values();
  Eigen::VectorXd r(k);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(k, n);
  if (loop_.Evaluate(model::ResidualKind::kImage, values.data(), sample, r.data(), J.data(), column_of_.data(), n) !=
      model::EvalStatus::kOk)
    return out;
  const Eigen::MatrixXd S = sigma_ * sigma_ * Eigen::MatrixXd::Identity(k, k) + J * covariance_ * J.transpose();
  out.chi2 = r.dot(S.ldlt().solve(r));
  out.threshold = ChiSquareQuantile(alarm_probability_, k);
  out.alarm = out.chi2 > out.threshold;
  out.evaluated = true;
  return out;
}

DriftExplanation DriftMonitor::Explain(const std::vector<model::Sample>& samples, bool may_start_late) const {
  DriftExplanation all = Fit(samples);
  if (!may_start_late || samples.size() < 2) return all;
  // One shift fitted to a sample from before the change and those after it
  // fits neither (about half of each χ²); the first sample unchanged and
  // the shift of the rest then fit better together.
  DriftExplanation later = Fit(std::vector<model::Sample>(samples.begin() + 1, samples.end()));
  const double first_unchanged = Fit({samples.front()}).chi2_before;
  if (later.group.empty() || first_unchanged + later.chi2_after >= all.chi2_after) return all;
  later.onset = 1;
  return later;
}

DriftExplanation DriftMonitor::Fit(const std::vector<model::Sample>& samples) const {
  const int k = loop_.ResidualSize(model::ResidualKind::kImage), n = static_cast<int>(free_.size());
  const Eigen::VectorXd values = model_.params.Values();
  // The stacked, whitened residuals and Jacobian of the samples.
  std::vector<Eigen::VectorXd> rs;
  std::vector<Eigen::MatrixXd> Js;
  for (const model::Sample& s : samples) {
    Eigen::VectorXd r(k);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(k, n);
    if (loop_.Evaluate(model::ResidualKind::kImage, values.data(), s, r.data(), J.data(), column_of_.data(), n) !=
        model::EvalStatus::kOk)
      continue;
    rs.push_back(r / sigma_);
    Js.push_back(J / sigma_);
  }
  const int rows = static_cast<int>(rs.size()) * k;
  Eigen::VectorXd R(rows);
  Eigen::MatrixXd A(rows, n);
  for (size_t i = 0; i < rs.size(); ++i) R.segment(i * k, k) = rs[i], A.middleRows(i * k, k) = Js[i];
  DriftExplanation best;
  best.chi2_before = R.squaredNorm();
  double best_score = std::numeric_limits<double>::infinity(), second_score = best_score;
  std::string second;
  // Groups: each link of the arm and of the head, each camera's intrinsics.
  std::map<std::string, std::vector<int>> groups;
  for (int c = 0; c < n; ++c) {
    const std::string& name = model_.params[free_[c]].name;
    const size_t dot = name.find('.');
    const size_t second = name.find('.', dot + 1);
    groups[second == std::string::npos ? name.substr(0, dot) : name.substr(0, second)].push_back(c);
  }
  for (const auto& [group, cols] : groups) {
    if (static_cast<int>(cols.size()) >= rows) continue;
    Eigen::MatrixXd Ag(rows, cols.size());
    for (size_t j = 0; j < cols.size(); ++j) Ag.col(j) = A.col(cols[j]);
    // The residual predicted minus measured moves by J·δ when the parameters
    // move by δ: the change that explains it is δ = −argmin ‖R − Ag·δ‖.
    const Eigen::VectorXd delta = Ag.colPivHouseholderQr().solve(R);
    const double after = (R - Ag * delta).squaredNorm();
    const double score = after + std::log(static_cast<double>(rows)) * cols.size();
    if (score >= best_score) {
      if (score < second_score) second_score = score, second = group;
      continue;
    }
    {
      second_score = best_score, second = best.group;
      best_score = score;
      best.group = group;
      best.parameters.clear();
      for (int c : cols) best.parameters.push_back(model_.params[free_[c]].name);
      best.shift = -delta;
      best.chi2_after = after;
      best.size = 0;
      for (size_t j = 0; j < cols.size(); ++j)
        best.size = std::max(best.size, std::abs(delta[j]) / std::sqrt(covariance_(cols[j], cols[j])));
    }
  }
  best.runner_up = second;
  best.runner_up_margin = second.empty() ? 0 : second_score - best_score;
  return best;
}

DriftDetector::Verdict DriftDetector::Observe(const DriftTest& test) {
  const bool was_suspect = suspect_;
  suspect_ = test.alarm && !was_suspect;
  if (test.alarm) return was_suspect ? Verdict::kDrift : Verdict::kSuspect;
  return was_suspect ? Verdict::kOutlier : Verdict::kWithin;
}

}  // namespace autocal::solver
