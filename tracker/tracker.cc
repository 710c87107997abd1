#include "tracker/tracker.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace autocal::tracker {

bool Options::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(settle_tolerance > 0) || !(settle_time > 0) || !(settle_margin >= 0) || !(max_log_gap > 0))
    return fail("settle and gap settings must be positive");
  if (background_frames < 3) return fail("background_frames must be at least 3");
  if (min_area < 1 || max_area < min_area) return fail("need 1 ≤ min_area ≤ max_area");
  if (!(min_fill > 0 && min_fill <= 1)) return fail("min_fill must lie in (0, 1]");
  if (min_detections < 1) return fail("min_detections must be at least 1");
  return true;
}

namespace {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
};

// A numeric CSV with the named columns, in that order, the first of which is
// a strictly increasing time; errors name file:line.
bool ReadTable(const std::string& path, const std::vector<std::string>& columns, Table* out,
               std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open the file; check the path in data.recording.";
    return false;
  }
  std::string line;
  int lineno = 0;
  std::vector<int> where;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (where.empty()) {
      out->header = fields;
      for (const std::string& c : columns) {
        auto it = std::find(fields.begin(), fields.end(), c);
        if (it == fields.end()) {
          *error = path + ":" + std::to_string(lineno) + ": missing column '" + c + "'.";
          return false;
        }
        where.push_back(static_cast<int>(it - fields.begin()));
      }
      continue;
    }
    if (fields.size() != out->header.size()) {
      *error = path + ":" + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
               " fields, but the header has " + std::to_string(out->header.size()) + ".";
      return false;
    }
    std::vector<double> row;
    for (size_t k = 0; k < where.size(); ++k) {
      const std::string& f = fields[where[k]];
      size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(f, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != f.size() || !std::isfinite(v)) {
        *error = path + ":" + std::to_string(lineno) + ": '" + f + "' in column " + columns[k] +
                 " is not a finite number.";
        return false;
      }
      row.push_back(v);
    }
    if (!out->rows.empty() && !(row[0] > out->rows.back()[0])) {
      *error = path + ":" + std::to_string(lineno) + ": time " + fields[where[0]] +
               " does not increase; timestamps must be strictly increasing.";
      return false;
    }
    out->rows.push_back(row);
    out->lines.push_back(lineno);
  }
  if (out->rows.empty()) {
    *error = path + ": no data rows.";
    return false;
  }
  return true;
}

struct Interval {
  double begin, end;
};

// Runs of log rows in which the given readings stay still: every reading
// within `tol` of its value 25 ms earlier and no gap in the log.
std::vector<Interval> StillIntervals(const Table& log, const std::vector<int>& cols, double tol,
                                     double min_time, double max_gap) {
  std::vector<Interval> out;
  const auto& r = log.rows;
  int start = -1;
  for (size_t i = 0; i < r.size(); ++i) {
    size_t j = i;
    while (j > 0 && r[i][0] - r[j][0] < 0.025) --j;
    bool still = i > 0 && r[i][0] - r[i - 1][0] <= max_gap && j < i;
    for (int c : cols) still = still && std::abs(r[i][c] - r[j][c]) <= tol;
    if (still && start < 0) start = static_cast<int>(j);
    if ((!still || i + 1 == r.size()) && start >= 0) {
      const double b = r[start][0], e = r[still ? i : i - 1][0];
      if (e - b >= min_time) out.push_back({b, e});
      start = -1;
    }
  }
  return out;
}

struct Detection {
  double u, v;
};

// The brightest compact blob of (frame − background), refined to an
// intensity-weighted centroid. Returns 0 found, 1 none, 2 ambiguous.
int Detect(const cv::Mat& frame, const cv::Mat& background, const Options& o, Detection* out) {
  cv::Mat diff;
  cv::subtract(frame, background, diff, cv::noArray(), CV_16S);
  cv::Mat mask = (frame >= o.bright_threshold) & (diff >= o.contrast_threshold);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = -1, second = -1;
  double best_score = 0, second_score = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    if (area < o.min_area || area > o.max_area) continue;
    if (static_cast<double>(area) / (w * h) < o.min_fill) continue;
    if (std::max(w, h) > o.max_elongation * std::min(w, h) + 1) continue;  // a disc, not a sliver
    const double score = area;
    if (score > best_score) {
      second = best, second_score = best_score;
      best = i, best_score = score;
    } else if (score > second_score) {
      second = i, second_score = score;
    }
  }
  if (best < 0) return 1;
  if (second >= 0 && second_score > 0.5 * best_score) return 2;
  const int x0 = std::max(0, stats.at<int>(best, cv::CC_STAT_LEFT) - 2);
  const int y0 = std::max(0, stats.at<int>(best, cv::CC_STAT_TOP) - 2);
  const int x1 = std::min(frame.cols - 1, stats.at<int>(best, cv::CC_STAT_LEFT) + stats.at<int>(best, cv::CC_STAT_WIDTH) + 1);
  const int y1 = std::min(frame.rows - 1, stats.at<int>(best, cv::CC_STAT_TOP) + stats.at<int>(best, cv::CC_STAT_HEIGHT) + 1);
  double sum = 0, sx = 0, sy = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double w = std::max(0, diff.at<short>(y, x) - 8);
      sum += w, sx += w * x, sy += w * y;
    }
  if (!(sum > 0)) return 1;
  out->u = sx / sum;
  out->v = sy / sum;
  return 0;
}

cv::Mat MedianOf(const std::vector<cv::Mat>& frames) {
  cv::Mat out(frames[0].size(), CV_8U);
  std::vector<uchar> values(frames.size());
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      for (size_t k = 0; k < frames.size(); ++k) values[k] = frames[k].at<uchar>(y, x);
      std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
      out.at<uchar>(y, x) = values[values.size() / 2];
    }
  return out;
}

bool NextGrey(cv::VideoCapture& cap, cv::Mat* grey) {
  cv::Mat frame;
  if (!cap.read(frame)) return false;
  if (frame.channels() == 1) *grey = frame;
  else cv::extractChannel(frame, *grey, 0);
  return true;
}

struct CameraResult {
  std::map<int, std::vector<Detection>> by_window;  // settled window → detections
  int frames = 0, no_tip = 0, ambiguous = 0;
  std::string error;
};

// Both passes over one camera's video.
void TrackCamera(const std::string& video, const Table& stamps, const std::vector<Interval>& still,
                 const std::vector<Interval>& settled, const Options& o, CameraResult* out) {
  const int frames = static_cast<int>(stamps.rows.size());
  auto segment_of = [&](double t) {
    for (size_t s = 0; s < still.size(); ++s)
      if (t >= still[s].begin && t <= still[s].end) return static_cast<int>(s);
    return -1;
  };
  // Pass 1: a median background per still segment from evenly spaced frames.
  std::vector<std::vector<int>> members(still.size());
  for (int f = 0; f < frames; ++f) {
    const int s = segment_of(stamps.rows[f][0]);
    if (s >= 0) members[s].push_back(f);
  }
  std::map<int, int> wanted;  // frame → segment
  for (size_t s = 0; s < still.size(); ++s) {
    const int m = static_cast<int>(members[s].size());
    if (m < 3) continue;
    const int k = std::min(m, o.background_frames);
    for (int i = 0; i < k; ++i) wanted[members[s][static_cast<size_t>(i) * (m - 1) / std::max(1, k - 1)]] = static_cast<int>(s);
  }
  std::vector<std::vector<cv::Mat>> samples(still.size());
  {
    cv::VideoCapture cap(video);
    if (!cap.isOpened()) {
      out->error = video + ": cannot open the video (missing, unreadable, or a codec OpenCV lacks).";
      return;
    }
    cv::Mat grey;
    for (int f = 0; f < frames; ++f) {
      if (!NextGrey(cap, &grey)) {
        out->error = video + ": the video ends at frame " + std::to_string(f) + " but its timestamps list " +
                     std::to_string(frames) + " frames (truncated?).";
        return;
      }
      auto it = wanted.find(f);
      if (it != wanted.end()) samples[it->second].push_back(grey.clone());
    }
  }
  std::vector<cv::Mat> background(still.size());
  for (size_t s = 0; s < still.size(); ++s)
    if (samples[s].size() >= 3) background[s] = MedianOf(samples[s]);
  // Pass 2: detections in the settled windows.
  cv::VideoCapture cap(video);
  cv::Mat grey;
  for (int f = 0; f < frames; ++f) {
    if (!NextGrey(cap, &grey)) break;
    ++out->frames;
    const double t = stamps.rows[f][0];
    int window = -1;
    for (size_t w = 0; w < settled.size(); ++w)
      if (t >= settled[w].begin + o.settle_margin && t <= settled[w].end - o.settle_margin) window = static_cast<int>(w);
    const int s = segment_of(t);
    if (window < 0 || s < 0 || background[s].empty()) continue;
    Detection d;
    const int r = Detect(grey, background[s], o, &d);
    if (r == 0) out->by_window[window].push_back(d);
    else if (r == 1) ++out->no_tip;
    else ++out->ambiguous;
  }
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

bool Track(const RecordingFiles& files, const model::RigLayout& layout, const Options& o,
           std::vector<TrackedSample>* samples, Stats* stats, std::string* error, const Progress& progress) {
  if (!o.IsValid(error)) return false;
  if (layout.left.dimensions != 2 || layout.right.dimensions != 2) {
    *error = "the tracker needs two-dimensional cameras";
    return false;
  }
  const int n = layout.NumJoints();
  std::vector<std::string> log_cols{"t"};
  for (int j = 1; j <= n; ++j) log_cols.push_back("joint_" + std::to_string(j));
  log_cols.push_back("cam_right");
  log_cols.push_back("cam_left");
  Table log, left_ts, right_ts;
  if (!ReadTable(files.joint_log, log_cols, &log, error) ||
      !ReadTable(files.left_timestamps, {"t", "frame"}, &left_ts, error) ||
      !ReadTable(files.right_timestamps, {"t", "frame"}, &right_ts, error))
    return false;
  for (const auto* ts : {&left_ts, &right_ts}) {
    const std::string& path = ts == &left_ts ? files.left_timestamps : files.right_timestamps;
    for (size_t f = 0; f < ts->rows.size(); ++f)
      if (ts->rows[f][1] != static_cast<double>(f)) {
        *error = path + ":" + std::to_string(ts->lines[f]) + ": frame " + std::to_string(static_cast<long>(ts->rows[f][1])) +
                 " where " + std::to_string(f) + " was expected; one row per frame, counting from 0.";
        return false;
      }
  }
  // The two videos must overlap in time, and the log must cover some of it;
  // frames outside the log's span are counted, not tracked.
  const double l0 = left_ts.rows.front()[0], l1 = left_ts.rows.back()[0];
  const double r0 = right_ts.rows.front()[0], r1 = right_ts.rows.back()[0];
  if (std::max(l0, r0) >= std::min(l1, r1)) {
    *error = files.left_timestamps + " and " + files.right_timestamps + ": the two videos do not overlap in time (" +
             std::to_string(l0) + "–" + std::to_string(l1) + " s and " + std::to_string(r0) + "–" +
             std::to_string(r1) + " s); were they recorded together?";
    return false;
  }
  const double g0 = log.rows.front()[0], g1 = log.rows.back()[0];
  if (g0 >= std::min(l1, r1) || g1 <= std::max(l0, r0)) {
    *error = files.joint_log + ": the joint log (" + std::to_string(g0) + "–" + std::to_string(g1) +
             " s) does not cover the videos (" + std::to_string(std::max(l0, r0)) + "–" +
             std::to_string(std::min(l1, r1)) + " s); check that both use the same clock.";
    return false;
  }
  // Columns of the log table: 0 t, 1..n joints, n+1 cam_right, n+2 cam_left.
  std::vector<int> all;
  for (int c = 1; c <= n + 2; ++c) all.push_back(c);
  const std::vector<Interval> settled = StillIntervals(log, all, o.settle_tolerance, o.settle_time, o.max_log_gap);
  const std::vector<Interval> still_right = StillIntervals(log, {n + 1}, o.settle_tolerance, 0.2, o.max_log_gap);
  const std::vector<Interval> still_left = StillIntervals(log, {n + 2}, o.settle_tolerance, 0.2, o.max_log_gap);
  *stats = Stats();
  stats->settled = static_cast<int>(settled.size());
  if (progress) progress("tracking", 0, 2);
  CameraResult left, right;
  std::thread other([&] { TrackCamera(files.right_video, right_ts, still_right, settled, o, &right); });
  TrackCamera(files.left_video, left_ts, still_left, settled, o, &left);
  other.join();
  if (progress) progress("tracking", 2, 2);
  for (const CameraResult* c : {&left, &right})
    if (!c->error.empty()) {
      *error = c->error;
      return false;
    }
  stats->frames_left = left.frames;
  stats->frames_right = right.frames;
  for (const Table* ts : {&left_ts, &right_ts})
    for (const auto& row : ts->rows) stats->frames_outside_log += row[0] < g0 || row[0] > g1;
  stats->rejected_no_tip = left.no_tip + right.no_tip;
  stats->rejected_ambiguous = left.ambiguous + right.ambiguous;
  samples->clear();
  for (size_t w = 0; w < settled.size(); ++w) {
    const auto& dl = left.by_window[static_cast<int>(w)];
    const auto& dr = right.by_window[static_cast<int>(w)];
    if (static_cast<int>(dl.size()) < o.min_detections || static_cast<int>(dr.size()) < o.min_detections) {
      ++stats->dropped_configurations;
      continue;
    }
    TrackedSample s;
    // Readings: the median of the log rows inside the window.
    s.sample.readings.resize(n + 2);
    for (int c = 0; c < n + 2; ++c) {
      std::vector<double> v;
      for (const auto& row : log.rows)
        if (row[0] >= settled[w].begin && row[0] <= settled[w].end) v.push_back(row[c + 1]);
      s.sample.readings[c] = Median(v);
    }
    auto median_uv = [](const std::vector<Detection>& d, double* u, double* v, double* spread) {
      std::vector<double> us, vs;
      for (const auto& x : d) us.push_back(x.u), vs.push_back(x.v);
      *u = Median(us);
      *v = Median(vs);
      std::vector<double> dev;
      for (const auto& x : d) dev.push_back(std::hypot(x.u - *u, x.v - *v));
      *spread = Median(dev);
    };
    median_uv(dl, &s.sample.u_left, &s.sample.v_left, &s.spread_left);
    median_uv(dr, &s.sample.u_right, &s.sample.v_right, &s.spread_right);
    s.detections_left = static_cast<int>(dl.size());
    s.detections_right = static_cast<int>(dr.size());
    s.t = 0.5 * (settled[w].begin + settled[w].end);
    samples->push_back(s);
  }
  return true;
}

}  // namespace autocal::tracker
