// The stream tracker's samples: each settled window's records of both
// cameras paired into one sample of medians (or a reason it is dropped), and
// each followed move's points paired into a sample per frame.
#include <algorithm>
#include <array>
#include <cmath>

#include "base/numbers.h"
#include "tracker/stream_parts.h"

namespace autocal::tracker {

using stream::Interval;

void StreamTracker::Impl::Resolve(int cam, int window, std::vector<Record> recs) {
  std::lock_guard<std::mutex> lock(out_mutex);
  auto& mine = records[cam][window];
  mine.insert(mine.end(), std::make_move_iterator(recs.begin()), std::make_move_iterator(recs.end()));
}

void StreamTracker::Impl::KeepMove(int cam, int w, std::vector<MotionPoint> points) {
  std::lock_guard<std::mutex> lock(out_mutex);
  followed[cam][w] = std::move(points);
  const auto other = followed[1 - cam].find(w);
  if (other == followed[1 - cam].end()) return;
  PairMove(w, followed[0][w], followed[1][w]);
  followed[0].erase(w), followed[1].erase(w);
}

void StreamTracker::Impl::PairMove(int w, const std::vector<MotionPoint>& lefts, const std::vector<MotionPoint>& rights) {
  // The right camera's track at each left frame's time: its own point there,
  // else linear between the right points on both sides (no further apart
  // than two pair tolerances, so across no lost frame).
  size_t k = 0;
  for (const MotionPoint& l : lefts) {
    while (k + 1 < rights.size() && rights[k + 1].t <= l.t) ++k;
    MotionPoint r;  // the right camera's at l.t
    if (!rights.empty() && std::abs(rights[k].t - l.t) <= 1e-6) {
      r = rights[k];
    } else if (k + 1 < rights.size() && rights[k].t < l.t && l.t < rights[k + 1].t &&
               rights[k + 1].t - rights[k].t <= 2 * o.pair_tolerance) {
      const MotionPoint &a = rights[k], &b = rights[k + 1];
      const double f = (l.t - a.t) / (b.t - a.t);
      r = {l.t, a.u + f * (b.u - a.u), a.v + f * (b.v - a.v), std::max(a.streak, b.streak),
           std::max(a.residual, b.residual), a.detected && b.detected, a.at_still && b.at_still};
    } else {
      ++stats.motion.unpaired;
      continue;
    }
    // Both tips where the settled tip is: the frame shows the settled
    // configuration again, with its error (docs/TRACKER.md, step 7).
    if (r.at_still && l.at_still) {
      ++stats.motion.at_still;
      continue;
    }
    std::vector<double> q;
    {
      std::lock_guard<std::mutex> lock(log_mutex);
      if (!Interpolate(l.t + o.log_offset, &q, /*smooth=*/true)) {
        ++stats.log_gaps;
        continue;
      }
    }
    TrackedSample s;
    s.configuration = -1;
    s.t = l.t;
    s.detections = 1;
    s.quality_left = s.quality_right = 1;
    s.sample.readings = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
    s.sample.u_left = l.u, s.sample.v_left = l.v, s.sample.u_right = r.u, s.sample.v_right = r.v;
    s.sample.t = l.t;
    s.sample.move = w;
    s.sample.sigma = std::hypot(o.motion.sigma_still, o.motion.blur_noise * std::max(l.streak, r.streak),
                                o.motion.fit_noise * std::max(l.residual, r.residual));
    if (r.detected && l.detected) s.sample.sigma = o.motion.sigma_detected;
    ++stats.motion.samples;
    ready.push_back(std::move(s));
  }
}

void StreamTracker::Impl::AdvanceResolved(int cam, int through) {
  {
    std::lock_guard<std::mutex> lock(out_mutex);
    resolved_through[cam] = std::max(resolved_through[cam], through);
  }
  MakeSamples();
}

// Turns every window both cameras have resolved into a sample (or a reason).
void StreamTracker::Impl::MakeSamples() {
  std::vector<Interval> windows;
  {
    std::lock_guard<std::mutex> lock(log_mutex);
    windows = Windows();
  }
  std::lock_guard<std::mutex> lock(out_mutex);
  const int through = std::min({resolved_through[0], resolved_through[1], static_cast<int>(windows.size())});
  for (; made < through; ++made) {
    const int w = made;
    std::optional<TrackedSample> s = MakeSample(w, windows[w], records[0][w], records[1][w]);
    if (s) ready.push_back(std::move(*s));
    records[0].erase(w), records[1].erase(w);
  }
}

namespace {

using Record = StreamTracker::Impl::Record;

long CountFound(const std::vector<Record>& records) {
  return std::count_if(records.begin(), records.end(),
                       [](const Record& r) { return r.detection.verdict == Verdict::kFound; });
}

// "left 9 of 12 frames with a tip (moving 2, no foreground 1)".
std::string Summary(const std::string& camera, const std::vector<Record>& records) {
  std::array<int, static_cast<int>(Verdict::kNumVerdicts)> count{};
  for (const Record& r : records) ++count[static_cast<int>(r.detection.verdict)];
  std::string out = camera + " " + std::to_string(count[0]) + " of " + std::to_string(records.size()) +
                    " frames with a tip";
  std::string why;
  for (int v = 1; v < static_cast<int>(Verdict::kNumVerdicts); ++v)
    if (count[v])
      why += (why.empty() ? "" : ", ") + std::string(VerdictName(static_cast<Verdict>(v))) + " " +
             std::to_string(count[v]);
  return why.empty() ? out : out + " (" + why + ")";
}

// No frame shows anything against the background.
bool Blank(const std::vector<Record>& records) {
  return !records.empty() && std::all_of(records.begin(), records.end(), [](const Record& r) {
    return r.detection.verdict == Verdict::kNoForeground;
  });
}

}  // namespace

// Each examined left frame with the nearest examined right frame within
// pair_tolerance (records are in time order), kept where both found the tip
// and the log covers their time.
std::vector<StreamTracker::Impl::FramePair> StreamTracker::Impl::PairRecords(const std::vector<Record>& lefts,
                                                                           const std::vector<Record>& rights) {
  std::vector<FramePair> pairs;
  size_t k = 0;
  for (const Record& l : lefts) {
    while (k + 1 < rights.size() && std::abs(rights[k + 1].t - l.t) <= std::abs(rights[k].t - l.t)) ++k;
    if (k >= rights.size() || std::abs(rights[k].t - l.t) > o.pair_tolerance) {
      ++stats.unpaired;
      continue;
    }
    ++stats.pairs;
    const Record& r = rights[k];
    if (l.detection.verdict != Verdict::kFound || r.detection.verdict != Verdict::kFound) continue;
    FramePair p{&l, &r, {}};
    bool covered;
    {
      std::lock_guard<std::mutex> lock(log_mutex);
      covered = Interpolate(0.5 * (l.t + r.t) + o.log_offset, &p.readings);
    }
    if (!covered) {
      ++stats.log_gaps;
      continue;
    }
    pairs.push_back(std::move(p));
  }
  return pairs;
}

// The sample of window w: the medians of its pairs' readings, times and
// tips, and the tips' spread about them.
TrackedSample StreamTracker::Impl::MedianSample(int w, const std::vector<FramePair>& pairs) const {
  const int n = rig.layout.NumJoints();
  TrackedSample s;
  s.configuration = w;
  s.detections = static_cast<int>(pairs.size());
  s.sample.readings.resize(n + 2);
  for (int c = 0; c < n + 2; ++c) {
    std::vector<double> v;
    for (const FramePair& p : pairs) v.push_back(p.readings[c]);
    s.sample.readings[c] = Median(v);
  }
  std::vector<double> t, ul, vl, ur, vr, ql, qr;
  for (const FramePair& p : pairs) {
    t.push_back(0.5 * (p.l->t + p.r->t));
    ul.push_back(p.l->detection.tip.u), vl.push_back(p.l->detection.tip.v), ql.push_back(p.l->detection.tip.quality);
    ur.push_back(p.r->detection.tip.u), vr.push_back(p.r->detection.tip.v), qr.push_back(p.r->detection.tip.quality);
  }
  s.t = Median(t);
  s.sample.u_left = Median(ul), s.sample.v_left = Median(vl);
  s.sample.u_right = Median(ur), s.sample.v_right = Median(vr);
  s.quality_left = Median(ql), s.quality_right = Median(qr);
  std::vector<double> dl, dr;
  for (const FramePair& p : pairs) {
    dl.push_back(std::hypot(p.l->detection.tip.u - s.sample.u_left, p.l->detection.tip.v - s.sample.v_left));
    dr.push_back(std::hypot(p.r->detection.tip.u - s.sample.u_right, p.r->detection.tip.v - s.sample.v_right));
  }
  s.spread_left = Median(dl), s.spread_right = Median(dr);
  // Beside the moving arm's samples, a settled one carries its noise, for
  // the weights: a median of n detections whose median distance from it is
  // the spread (per coordinate σ ≈ spread / 1.18, and 1.25 σ/√n for the
  // median), at least 0.02 px (the rendered recordings' settled error).
  if (o.motion.enabled)
    s.sample.sigma = std::max(0.02, 1.06 * std::max(s.spread_left, s.spread_right) /
                                        std::sqrt(static_cast<double>(pairs.size())));
  for (const FramePair& p : pairs)
    if (!p.l->crop.empty() && !p.r->crop.empty()) {
      s.thumb_left = p.l->crop, s.thumb_right = p.r->crop;
      break;
    }
  return s;
}

// One sample per settled window, or the reason it has none (out_mutex held).
std::optional<TrackedSample> StreamTracker::Impl::MakeSample(int w, const Interval& window,
                                                             const std::vector<Record>& lefts,
                                                             const std::vector<Record>& rights) {
  ++stats.settled;
  const std::string where = "configuration " + std::to_string(w) + " (log " +
                            LogSpan(window.begin, window.end, log_start) + ")";
  auto drop = [&](const std::string& brief, const std::string& detail) {
    stats.dropped.push_back({w, window.begin, window.end, brief, where + ": " + detail});
  };
  if (lefts.empty() && rights.empty()) {
    if (!stats.stopped) drop("no frames", "no frame of either video falls in it");
    return std::nullopt;
  }
  const std::vector<FramePair> pairs = PairRecords(lefts, rights);
  const std::string both = Summary("left", lefts) + ", " + Summary("right", rights);
  const double found_left = static_cast<double>(CountFound(lefts)) / std::max<size_t>(1, lefts.size());
  const double found_right = static_cast<double>(CountFound(rights)) / std::max<size_t>(1, rights.size());
  if (std::min(found_left, found_right) < o.min_found_fraction) {
    const bool hidden = Blank(lefts) || Blank(rights);
    const std::string why =
        hidden ? "no frame shows anything tip-like against the background: the tip is hidden, or, if the arm "
                 "stood still for as long as the camera did, the background holds the tip (keep the head still "
                 "while the arm visits several configurations)"
               : "the tip is found in too few of its frames (min_found_fraction " + FormatFixed(o.min_found_fraction) +
                     "), so it is likely partly hidden";
    const bool left_worse = found_left <= found_right;
    const std::vector<Record>& worse = left_worse ? lefts : rights;
    drop(std::string(hidden ? "hidden" : "partly hidden") + ": " + (left_worse ? "left" : "right") + " tip in " +
             std::to_string(CountFound(worse)) + " of " + std::to_string(worse.size()) + " frames",
         why + "; " + both);
    return std::nullopt;
  }
  if (static_cast<int>(pairs.size()) < o.min_detections) {
    drop("too few frame pairs (" + std::to_string(pairs.size()) + " of " + std::to_string(o.min_detections) + ")",
         std::to_string(pairs.size()) + " frame pairs with the tip in both images, " +
             std::to_string(o.min_detections) + " needed; " + both);
    return std::nullopt;
  }
  TrackedSample s = MedianSample(w, pairs);
  if (std::max(s.spread_left, s.spread_right) > o.max_spread) {
    drop("detections disagree (spread " + FormatFixed(std::max(s.spread_left, s.spread_right)) + " px)",
         "its detections disagree (spread " + FormatFixed(s.spread_left) + " px left, " + FormatFixed(s.spread_right) +
             " px right; max_spread " + FormatFixed(o.max_spread) + "): the tip moved, or something else was taken for it");
    return std::nullopt;
  }
  return s;
}

}  // namespace autocal::tracker
