#include "solver/prior.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "base/numbers.h"

namespace autocal::solver {

std::vector<PriorHold> PriorHolds(const model::ParameterTable& table, const std::vector<int>& free,
                                  const Eigen::MatrixXd& covariance) {
  std::vector<PriorHold> out;
  const bool have = covariance.rows() == static_cast<int>(free.size());
  for (size_t c = 0; c < free.size(); ++c) {
    const model::Parameter& p = table[free[c]];
    if (!p.HasPrior()) continue;
    const double var = have ? covariance(c, c) : std::numeric_limits<double>::quiet_NaN();
    out.push_back({p.name, p.prior_sigma, var >= 0 ? std::sqrt(var) : std::numeric_limits<double>::quiet_NaN()});
  }
  return out;
}

int AddPriorInformation(const model::ParameterTable& table, const std::vector<int>& free, double sigma,
                        Eigen::MatrixXd* jtj) {
  int added = 0;
  for (size_t c = 0; c < free.size(); ++c)
    if (const model::Parameter& p = table[free[c]]; p.HasPrior()) {
      (*jtj)(c, c) += (sigma / p.prior_sigma) * (sigma / p.prior_sigma);
      ++added;
    }
  return added;
}

std::string PriorSentence(const std::vector<PriorHold>& holds, const model::RigLayout& layout,
                          const std::string& length_unit) {
  if (holds.empty()) return "";
  auto stds = [&](const PriorHold& h) {
    const std::string unit = model::ParameterUnit(h.name, length_unit, layout);
    return h.name + " (" + FormatNumber(h.prior_std, 3) + " → " + FormatNumber(h.posterior_std, 3) + " " + unit + ")";
  };
  std::vector<std::string> held, shared;
  int determined = 0;
  for (const PriorHold& h : holds) {
    if (!std::isfinite(h.posterior_std)) continue;
    if (h.Held()) held.push_back(stds(h));
    else if (h.Determined()) ++determined;
    else shared.push_back(stds(h));
  }
  // At most kListed named in each list; result.yaml has them all.
  constexpr size_t kListed = 8;
  auto list = [&](std::ostringstream& out, const std::vector<std::string>& names) {
    for (size_t i = 0; i < names.size() && i < kListed; ++i) out << (i ? ", " : "") << names[i];
    if (names.size() > kListed) out << ", and " << names.size() - kListed << " more (result.yaml: priors)";
  };
  std::ostringstream out;
  out << "the data determine " << determined << " of the " << holds.size()
      << " parameters with a prior (std below " << PriorHold::kDetermined << " of the prior's)";
  if (!held.empty()) {
    out << "; the prior holds " << held.size() << " (the data leave them near nominal, std prior → posterior): ";
    list(out, held);
  }
  if (!shared.empty()) {
    out << "; prior and data share " << shared.size() << ": ";
    list(out, shared);
  }
  return out.str();
}

}  // namespace autocal::solver
