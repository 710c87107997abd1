// The log's side of the stream tracker: where a log time falls among the
// settled windows and the cameras' still segments, and the readings at a time.
#include <algorithm>

#include "model/trajectory.h"
#include "tracker/stream_parts.h"

namespace autocal::tracker {

using stream::Interval;
using stream::kInf;
using stream::kLookBack;
using stream::Place;
using stream::StillRuns;
using stream::Where;

namespace stream {

std::vector<Interval> Trimmed(const std::vector<Interval>& runs, double margin) {
  std::vector<Interval> windows;
  for (const Interval& r : runs)
    if (r.end - r.begin > 2 * margin) windows.push_back({r.begin + margin, r.end - margin});
  return windows;
}

std::vector<int> ReadingColumns(const model::RigLayout& layout) {
  std::vector<int> cols;
  for (int c = 1; c <= layout.NumReadings(); ++c) cols.push_back(c);
  return cols;
}

}  // namespace stream

std::vector<Interval> StreamTracker::Impl::Windows() const { return stream::Trimmed(all_runs.closed(), o.settle_margin); }

Place StreamTracker::Impl::Window(double tl) const {
  return Locate(tl, Windows(), all_runs, o.settle_margin, o.settle_time);
}

Place StreamTracker::Impl::Segment(Camera cam, double tl) const {
  const StillRuns& runs = cam == Camera::kLeft ? left_runs : right_runs;
  return Locate(tl, runs.closed(), runs, 0.0, min_segment);
}

Place StreamTracker::Impl::Locate(double tl, const std::vector<Interval>& closed, const StillRuns& runs, double m,
                                  double min_time) const {
  Place p;
  const auto it = std::lower_bound(closed.begin(), closed.end(), tl,
                                   [](const Interval& w, double t) { return w.end < t; });
  if (it != closed.end() && tl >= it->begin) {
    p.where = Where::kIn, p.index = static_cast<int>(it - closed.begin()), p.interval = *it;
    return p;
  }
  const double horizon = log_ended ? kInf : (rows.empty() ? -kInf : rows.back()[0]);
  if (runs.open()) {
    const double b = runs.open_begin(rows);
    if (tl < b + m) {
      // Before the open run's trimmed start: out, unless an earlier closed
      // interval could still… (closed ones are final, and tl is not in one).
      p.where = Where::kOut;
      return p;
    }
    if (tl <= horizon - m && horizon - b >= min_time) {
      p.where = Where::kIn, p.index = static_cast<int>(closed.size()), p.interval = {b + m, kInf};
      return p;
    }
    return p;  // unknown: the run may yet be too short, or end before tl + m
  }
  // No run open: a run starting later begins no earlier than a look-back
  // and a gap before the last row.
  if (log_ended || tl + kLookBack + o.max_log_gap - m < horizon) p.where = Where::kOut;
  return p;
}

bool StreamTracker::Impl::Interpolate(double t, std::vector<double>* readings, bool smooth) const {
  const auto& r = rows;
  auto it = std::lower_bound(r.begin(), r.end(), t, [](const std::vector<double>& row, double x) { return row[0] < x; });
  if (it == r.end()) return false;
  if ((*it)[0] == t) {
    readings->assign(it->begin() + 1, it->end());
    return true;
  }
  if (it == r.begin()) return false;
  const auto& a = *(it - 1);
  const auto& b = *it;
  if (b[0] - a[0] > o.max_log_gap) return false;
  if (smooth) {
    const auto first = it - 1 == r.begin() ? it - 1 : it - 2, last = it + 1 == r.end() ? it : it + 1;
    std::vector<double> times;
    std::vector<Eigen::VectorXd> values;
    for (auto row = first; row <= last; ++row) {
      times.push_back((*row)[0]);
      values.push_back(Eigen::Map<const Eigen::VectorXd>(row->data() + 1, static_cast<Eigen::Index>(row->size() - 1)));
    }
    Eigen::VectorXd q;
    model::JointTrajectory(std::move(times), std::move(values)).At(t, &q);
    readings->assign(q.data(), q.data() + q.size());
    return true;
  }
  const double w = (t - a[0]) / (b[0] - a[0]);
  readings->resize(a.size() - 1);
  for (size_t c = 1; c < a.size(); ++c) (*readings)[c - 1] = a[c] + w * (b[c] - a[c]);
  return true;
}

std::vector<std::pair<double, double>> SettledWindows(const std::vector<std::vector<double>>& rows,
                                                      const model::RigLayout& layout, const Options& o) {
  StillRuns runs(stream::ReadingColumns(layout), o.settle_tolerance, o.settle_time, o.max_log_gap);
  std::vector<std::vector<double>> seen;
  for (const auto& row : rows) {
    seen.push_back(row);
    runs.Add(seen);
  }
  if (!seen.empty()) runs.End(seen);
  std::vector<std::pair<double, double>> out;
  for (const Interval& w : stream::Trimmed(runs.closed(), o.settle_margin)) out.emplace_back(w.begin, w.end);
  return out;
}

}  // namespace autocal::tracker
