#include "base/numbers.h"

#include <iomanip>
#include <sstream>

namespace autocal {

std::string FormatNumber(double v, int significant) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream o;
  o << std::setprecision(significant) << v;
  return o.str();
}

std::string FormatFixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  if (std::abs(v) >= 1e10) return FormatNumber(v, 6);
  std::ostringstream o;
  o << std::fixed << std::setprecision(decimals) << v;
  return o.str();
}

}  // namespace autocal
