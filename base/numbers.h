// The numbers every library reports: one median, and one way to print a
// number for a person.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace autocal {

// The median of `v`: its element at index n/2 once sorted, so of an even
// count the upper of the two middle values (a value of the data, never a
// mean of two); NaN for an empty `v`.
template <class T>
T Median(std::vector<T> v) {
  if (v.empty()) return std::numeric_limits<T>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// `v` with `significant` significant digits, the shortest way ("0.0192",
// "1.2e+05"); "-" when it is not finite, for a figure that does not exist.
std::string FormatNumber(double v, int significant = 4);

// `v` with `decimals` digits after the point ("126.475"), for times and
// pixels; beyond 10¹⁰ in magnitude in `significant` digits instead, so that
// no number prints in hundreds of digits; "-" when it is not finite.
std::string FormatFixed(double v, int decimals = 3);

}  // namespace autocal
