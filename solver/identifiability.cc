#include "solver/identifiability.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <Eigen/LU>

#include "solver/calibration.h"

namespace autocal::solver {

namespace {

std::string JoinNames(const std::vector<std::pair<std::string, double>>& members) {
  std::ostringstream out;
  for (size_t i = 0; i < members.size(); ++i) {
    if (i) out << ", ";
    out << members[i].first << " (" << std::showpos << std::fixed << std::setprecision(2)
        << members[i].second << std::noshowpos << ")";
  }
  return out.str();
}

// A direction (unit vector in column-scaled variables) with its members named.
Direction Describe(Eigen::VectorXd v, double rel, bool null, const std::vector<std::string>& names,
                   const Eigen::VectorXd& scale_dir, double member_threshold) {
  Direction d;
  d.relative_singular_value = rel;
  d.null = null;
  Eigen::Index big;
  v.cwiseAbs().maxCoeff(&big);
  if (v[big] < 0) v = -v;
  d.is_scale = scale_dir.norm() > 0 && std::abs(v.dot(scale_dir)) > 0.99;
  std::vector<int> order(v.size());
  for (int c = 0; c < v.size(); ++c) order[c] = c;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(v[a]) > std::abs(v[b]); });
  for (int c : order)
    if (std::abs(v[c]) >= member_threshold) d.members.emplace_back(names[c], v[c]);
  return d;
}

// The scale direction of eq. (29) in column-scaled variables: every free
// length in proportion to its value.
Eigen::VectorXd ScaleDirection(const model::ParameterTable& table, const std::vector<int>& free,
                               const Eigen::VectorXd& x, const Eigen::VectorXd& norms) {
  Eigen::VectorXd dir = Eigen::VectorXd::Zero(free.size());
  for (size_t c = 0; c < free.size(); ++c)
    if (table[free[c]].is_length) dir[c] = x[c] * norms[c];
  if (dir.norm() > 0) dir.normalize();
  return dir;
}

// What a null direction moves, from its members' names.
std::string KindOf(const Direction& d) {
  if (d.is_scale) return "scale";
  bool angles = true, lengths = true, offsets = true;
  for (const auto& [name, value] : d.members) {
    const std::string p = name.substr(name.rfind('.') + 1);
    const bool angle = p == "theta_off" || p == "alpha" || p == "beta";
    const bool length = p == "s" || p == "a";
    angles = angles && angle;
    lengths = lengths && length;
    offsets = offsets && p == "s";
  }
  if (offsets && d.members.size() >= 2) return "parallel axes";
  if (angles) return "rotation";
  if (lengths) return "translation";
  return "mixed";
}

// Several null directions at once: the SVD gives an arbitrary orthonormal
// basis of their span, each vector a mixture. A basis that a person can act
// on: the scale direction (eq. 29) by itself when it lies in the span, and
// the rest taken where the length the scale moves most stays put (the unit a
// user would fix), so that they carry no share of the scale; then pivots
// chosen by column-pivoted QR and the combinations that move one pivot and
// hold the others (B·B[P,:]⁻¹). Each such direction names its pivot as the
// fix, and fixing all the pivots removes them all.
std::vector<Eigen::VectorXd> SeparateNullSpace(Eigen::MatrixXd basis, const Eigen::VectorXd& scale_dir,
                                               std::vector<int>* pivots) {
  std::vector<Eigen::VectorXd> out;
  pivots->clear();
  if (scale_dir.norm() > 0 && (basis.transpose() * scale_dir).norm() > 0.99) {
    out.push_back(scale_dir);
    pivots->push_back(-1);
    Eigen::Index unit;
    scale_dir.cwiseAbs().maxCoeff(&unit);
    // The combinations of the basis with no component at `unit`.
    Eigen::JacobiSVD<Eigen::MatrixXd> row(basis.row(unit), Eigen::ComputeFullV);
    basis = basis * row.matrixV().rightCols(basis.cols() - 1);
  }
  const Eigen::Index k = basis.cols();
  if (k == 0) return out;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(basis.transpose());
  std::vector<int> chosen;
  for (Eigen::Index j = 0; j < k; ++j) chosen.push_back(qr.colsPermutation().indices()[j]);
  Eigen::MatrixXd at_pivots(k, k);
  for (Eigen::Index j = 0; j < k; ++j) at_pivots.row(j) = basis.row(chosen[j]);
  const Eigen::MatrixXd simple = basis * at_pivots.inverse();
  for (Eigen::Index j = 0; j < k; ++j) {
    out.push_back(simple.col(j).normalized());
    pivots->push_back(chosen[j]);
  }
  return out;
}

}  // namespace

std::string ExplainNull(const std::vector<Direction>& directions) {
  std::ostringstream msg;
  int nulls = 0;
  for (const Direction& d : directions) nulls += d.null;
  int index = 0;
  for (const Direction& d : directions) {
    if (!d.null) continue;
    ++index;
    msg << " ";
    if (nulls > 1) msg << "Null direction " << index << " of " << nulls << " (" << d.kind << "): ";
    if (d.is_scale) {
      msg << (nulls > 1 ? "the" : "The") << " overall scale is free (all lengths together: " << JoinNames(d.members)
          << "); fix one length to set the unit (paper eq. 29).";
    } else if (d.kind == "parallel axes") {
      msg << (nulls > 1 ? "these" : "These") << " offsets along parallel axes move together without changing any "
          << "residual: " << JoinNames(d.members) << "; make the link between the parallel axes Hayati (no s), or fix "
          << (d.fix.empty() ? "one of them" : d.fix) << ".";
    } else {
      msg << (nulls > 1 ? "these" : "These") << " move together without changing any residual: "
          << JoinNames(d.members) << "; fix " << (d.fix.empty() ? "one of them" : d.fix)
          << ", or change a link's convention (D-H to Hayati for parallel axes).";
    }
  }
  return msg.str();
}

std::vector<Direction> NullDirectionsOfNormalMatrix(const Eigen::MatrixXd& jtj, const model::ParameterTable& table,
                                                    const std::vector<int>& free, const Eigen::VectorXd& x,
                                                    double threshold, const IdentifiabilityOptions& options) {
  const Eigen::VectorXd norms = jtj.diagonal().cwiseMax(0).cwiseSqrt();
  const Eigen::VectorXd inv = norms.unaryExpr([](double v) { return v > 0 ? 1.0 / v : 1.0; });
  const Eigen::MatrixXd scaled = inv.asDiagonal() * jtj * inv.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaled);
  std::vector<Direction> out;
  if (eig.info() != Eigen::Success) return out;
  std::vector<std::string> names;
  for (int c : free) names.push_back(table[c].name);
  const Eigen::VectorXd scale_dir = ScaleDirection(table, free, x, norms);
  const Eigen::VectorXd ev = eig.eigenvalues();  // ascending
  const double top = std::max(ev.maxCoeff(), 1e-300);
  for (int i = 0; i < ev.size(); ++i) {
    const double rel = std::sqrt(std::max(ev[i], 0.0) / top);
    if (rel > threshold) break;
    out.push_back(Describe(eig.eigenvectors().col(i), rel, true, names, scale_dir, options.member_threshold));
  }
  return out;
}

bool IdentifiabilityOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(null_threshold > 0 && null_threshold < weak_threshold))
    return fail("null_threshold must be positive and below weak_threshold");
  if (!(weak_threshold < 1)) return fail("weak_threshold must be below 1 (both are relative singular values)");
  if (!(member_threshold > 0 && member_threshold < 1)) return fail("member_threshold must lie in (0, 1)");
  return true;
}

namespace {

// The directions the analysis names, weakest first: the null space separated
// into directions a person can act on (each with the parameter to fix), then
// the weak ones as the SVD gives them.
void FindDirections(const Eigen::MatrixXd& scaled, const Eigen::BDCSVD<Eigen::MatrixXd>& svd,
                    const std::vector<std::string>& names, const Eigen::VectorXd& scale_dir,
                    const IdentifiabilityOptions& options, IdentifiabilityReport* report) {
  const Eigen::VectorXd sv = svd.singularValues();
  const double smax = sv.size() ? sv[0] : 0.0;
  const int n = static_cast<int>(names.size());
  std::vector<int> null_columns;
  for (int i = static_cast<int>(sv.size()) - 1; i >= 0; --i)
    if (!(smax > 0 && sv[i] / smax > options.null_threshold)) null_columns.push_back(i);
  if (!null_columns.empty()) {
    Eigen::MatrixXd basis(n, null_columns.size());
    for (size_t j = 0; j < null_columns.size(); ++j) basis.col(j) = svd.matrixV().col(null_columns[j]);
    std::vector<int> pivots;
    const std::vector<Eigen::VectorXd> separated =
        null_columns.size() > 1 ? SeparateNullSpace(basis, scale_dir, &pivots) : std::vector<Eigen::VectorXd>{basis.col(0)};
    if (null_columns.size() == 1) pivots = {-1};
    for (size_t j = 0; j < separated.size(); ++j) {
      const double rel = smax > 0 ? (scaled * separated[j]).norm() / smax : 0.0;
      Direction d = Describe(separated[j], rel, true, names, scale_dir, options.member_threshold);
      d.kind = KindOf(d);
      d.fix = pivots[j] >= 0 ? names[pivots[j]] : (!d.is_scale && !d.members.empty() ? d.members.front().first : "");
      report->directions.push_back(d);
    }
  }
  for (int i = static_cast<int>(sv.size()) - 1; i >= 0; --i) {
    const double rel = smax > 0 ? sv[i] / smax : 0.0;
    if (rel > options.weak_threshold) break;
    if (rel <= options.null_threshold) continue;
    report->directions.push_back(Describe(svd.matrixV().col(i), rel, false, names, scale_dir, options.member_threshold));
  }
}

// The analysis in one sentence, with what to do.
std::string Verdict(const IdentifiabilityReport& report) {
  const int n = report.num_free;
  std::ostringstream msg;
  if (report.Identifiable() && report.directions.empty()) {
    msg << "All " << n << " free parameters are identifiable from these configurations (rank "
        << report.rank << " of " << n << ", condition number " << std::setprecision(3)
        << report.condition_number << ").";
  } else if (report.Identifiable()) {
    msg << "All " << n << " free parameters are identifiable, but " << report.directions.size()
        << " direction(s) are weak (condition number " << std::setprecision(3)
        << report.condition_number << "); their parameters will have large std.";
  } else {
    msg << "Not identifiable: rank " << report.rank << " of " << n << " free parameters.";
    for (const std::string& z : report.zero_columns)
      msg << " " << z << " changes no residual with these configurations; fix it or add "
          << "configurations that move it.";
    msg << ExplainNull(report.directions);
  }
  return msg.str();
}

}  // namespace

IdentifiabilityReport AnalyzeIdentifiability(const model::Rig& rig,
                                             const std::vector<model::Sample>& samples,
                                             model::ResidualKind kind,
                                             const IdentifiabilityOptions& options) {
  IdentifiabilityReport report;
  const model::LoopModel model(rig.layout);
  CalibrationProblem problem(model, rig.params, samples, kind);
  report.num_free = problem.NumParameters();
  report.num_residuals = problem.NumBlocks() * problem.BlockSize();
  if (report.num_free == 0) {
    report.evaluated = true;
    report.message = "No parameter is free; there is nothing to identify.";
    return report;
  }
  if (samples.empty()) {
    report.message = "There are no configurations to analyse, so identifiability could not be analysed.";
    return report;
  }
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  const Eigen::VectorXd x = problem.FreeValues();
  if (!StackResiduals(problem, x, &r, &J) || !J.allFinite()) {
    std::string reason;
    const int bad = problem.FirstInvalidSample(x, &reason);
    std::ostringstream msg;
    if (bad >= 0)
      msg << "The model cannot be evaluated at sample " << bad + 1 << " (" << reason
          << "), so identifiability could not be analysed; correct the nominal rig.";
    else
      msg << "The Jacobian at the nominal rig is not finite, so identifiability could not be analysed; "
             "correct the nominal rig.";
    report.message = msg.str();
    return report;
  }
  report.evaluated = true;
  const int n = report.num_free;
  const std::vector<int>& free = problem.free();

  // Column scaling; a column that is zero (to rounding) is its own report.
  Eigen::VectorXd norms = J.colwise().norm().transpose();
  const double max_norm = norms.maxCoeff();
  for (int c = 0; c < n; ++c) {
    if (!(norms[c] > max_norm * 1e-13)) {
      report.zero_columns.push_back(rig.params[free[c]].name);
      norms[c] = 1.0;  // leave it in; its singular value will be ~0
    }
  }
  const Eigen::MatrixXd scaled = J * norms.cwiseInverse().asDiagonal();

  Eigen::BDCSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  Eigen::BDCSVD<Eigen::MatrixXd> raw_svd(J);
  const Eigen::VectorXd raw = raw_svd.singularValues();
  report.singular_values.assign(sv.data(), sv.data() + sv.size());
  const double smax = sv.size() ? sv[0] : 0.0;
  report.condition_number = sv.size() && sv[sv.size() - 1] > 0
                                ? smax / sv[sv.size() - 1]
                                : std::numeric_limits<double>::infinity();
  report.raw_condition_number = raw.size() && raw[raw.size() - 1] > 0
                                    ? raw[0] / raw[raw.size() - 1]
                                    : std::numeric_limits<double>::infinity();
  const Eigen::VectorXd scale_dir = ScaleDirection(rig.params, free, x, norms);

  report.rank = 0;
  for (int i = 0; i < sv.size(); ++i) {
    const double rel = smax > 0 ? sv[i] / smax : 0.0;
    if (rel > options.null_threshold) ++report.rank;
  }
  std::vector<std::string> names;
  for (int c : free) names.push_back(rig.params[c].name);
  FindDirections(scaled, svd, names, scale_dir, options, &report);
  report.message = Verdict(report);
  return report;
}

std::string FormatReport(const IdentifiabilityReport& report) {
  std::ostringstream out;
  out << report.message << "\n";
  if (!report.evaluated || report.num_free == 0) return out.str();
  out << "  free parameters " << report.num_free << ", residuals " << report.num_residuals
      << ", rank " << report.rank << ", condition number (scaled columns) "
      << std::setprecision(3) << report.condition_number << ", unscaled "
      << report.raw_condition_number << "\n";
  out << "  relative singular values:";
  const double smax = report.singular_values.empty() ? 1.0 : report.singular_values[0];
  for (double s : report.singular_values) out << " " << std::setprecision(2) << s / smax;
  out << "\n";
  for (const Direction& d : report.directions) {
    out << "  " << (d.null ? "null" : "weak") << " direction (σ/σmax = " << std::setprecision(2)
        << d.relative_singular_value << ")" << (d.is_scale ? " [overall scale]" : "") << ": "
        << JoinNames(d.members) << "\n";
  }
  return out.str();
}

}  // namespace autocal::solver
