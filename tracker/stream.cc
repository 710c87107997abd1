#include "tracker/stream.h"

#include "base/numbers.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "model/trajectory.h"
#include "tracker/background.h"
#include "tracker/detect.h"
#include "tracker/jpeg.h"
#include "tracker/motion.h"

namespace autocal::tracker {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLookBack = 0.025;  // s: a reading is still when within tolerance of its value this long before
constexpr double kStillCrop = 0.1;  // px from the still tips' median: the frames whose crops make the moves' template

struct Interval {
  double begin, end;
};

// Runs of log rows in which the given readings stay still: every reading
// within `tol` of its value 25 ms earlier, and no gap in the log; kept when
// at least `min_time` long. Fed one row at a time; a run is closed by the
// first row that is not still (or by End).
class StillRuns {
 public:
  StillRuns(std::vector<int> cols, double tol, double min_time, double max_gap)
      : cols_(std::move(cols)), tol_(tol), min_time_(min_time), max_gap_(max_gap) {}

  void Add(const std::vector<std::vector<double>>& r) {
    const size_t i = r.size() - 1;
    if (i > 0 && r[i][0] - r[i - 1][0] > max_gap_) after_gap_ = i;
    while (j_ + 1 < i && r[i][0] - r[j_ + 1][0] >= kLookBack) ++j_;
    const size_t back = j_;  // the latest row at least 25 ms earlier, if any
    bool still = back < i && back >= after_gap_ && r[i][0] - r[back][0] >= kLookBack;
    for (int c : cols_) still = still && std::abs(r[i][c] - r[back][c]) <= tol_;
    if (still && start_ < 0) start_ = static_cast<long>(back);
    if (still) last_ = r[i][0];
    if (!still && start_ >= 0) Close(r[start_][0], r[i - 1][0]);
  }
  void End(const std::vector<std::vector<double>>& r) {
    if (start_ >= 0) Close(r[start_][0], last_);
  }
  const std::vector<Interval>& closed() const { return closed_; }
  bool open() const { return start_ >= 0; }
  double open_begin(const std::vector<std::vector<double>>& r) const { return r[start_][0]; }

 private:
  void Close(double b, double e) {
    if (e - b >= min_time_) closed_.push_back({b, e});
    start_ = -1;
  }
  std::vector<int> cols_;
  double tol_, min_time_, max_gap_;
  std::vector<Interval> closed_;
  long start_ = -1;
  size_t j_ = 0, after_gap_ = 0;
  double last_ = 0;
};

// Where a log time falls: in interval k (of the trimmed, qualified runs),
// outside all of them, or not yet decided by the log.
enum class Where { kIn, kOut, kUnknown };
struct Place {
  Where where = Where::kUnknown;
  int index = -1;          // the interval, when kIn
  Interval interval{0, 0};  // its extent (end +∞ while it is still open)
};

}  // namespace

// One camera's frames: segments and their backgrounds, examined frames,
// records resolved per window.
struct CameraState;

struct StreamTracker::Impl {
  model::RigLayout layout;
  Options o;
  std::string overlay_dir;

  // The log, shared by both cameras.
  mutable std::mutex log_mutex;
  std::vector<std::vector<double>> rows;  // t, readings…
  StillRuns all_runs, right_runs, left_runs;
  bool log_ended = false;
  double min_segment;
  // The first reading's time, for messages (Stats::log_start); read without
  // log_mutex by the threads that make samples.
  std::atomic<double> log_start{std::numeric_limits<double>::quiet_NaN()};

  // Resolved records per window and camera, and the samples made of them.
  struct Record {
    int frame = 0;
    double t = 0;     // video clock
    int window = -1;  // settled configuration
    Detection detection;
    cv::Mat crop;     // grey, around the frame's best blob, for the report
    cv::Point crop_centre;
    cv::Point crop_origin;  // the crop's top left in the frame (clipped at the border)
  };
  mutable std::mutex out_mutex;
  std::map<int, std::vector<Record>> records[2];
  int resolved_through[2] = {0, 0};  // windows < this are final for the camera
  int made = 0;                      // windows < this have been turned into samples (or dropped)
  std::vector<TrackedSample> ready;
  Stats stats;
  std::vector<SegmentBackground> backgrounds;
  std::string error;

  std::unique_ptr<CameraState> cams[2];

  // tracker.motion: each camera's followed moves, by the index of the window
  // that ends them (out_mutex), until the other camera's is in.
  struct MotionPoint {
    double t = 0;  // video clock
    double u = 0, v = 0, streak = 0, residual = 0;
    bool detected = false;  // placed by the settled detector
    bool at_still = false;  // at a still tip of its move (motion.still_radius)
  };
  std::map<int, std::vector<MotionPoint>> followed[2];

  Impl(const model::RigLayout& l, const Options& options, const std::string& overlay);
  ~Impl();
  // A camera's tip through the move before window w (empty when it could
  // not be followed); pairs it with the other camera's once both are in.
  void KeepMove(int cam, int w, std::vector<MotionPoint> points);
  // One sample per left point with the right track on both sides of its time
  // (out_mutex held).
  void PairMove(int w, const std::vector<MotionPoint>& lefts, const std::vector<MotionPoint>& rights);

  // The settled windows: the qualified runs of every reading, trimmed by
  // settle_margin at both ends.
  Place Window(double tl) const {
    const double m = o.settle_margin;
    std::vector<Interval> windows;
    for (const Interval& r : all_runs.closed())
      if (r.end - r.begin > 2 * m) windows.push_back({r.begin + m, r.end - m});
    return Locate(tl, windows, all_runs, m, o.settle_time);
  }
  // A camera's still segments (no margin).
  Place Segment(Camera cam, double tl) const {
    const StillRuns& runs = cam == Camera::kLeft ? left_runs : right_runs;
    return Locate(tl, runs.closed(), runs, 0.0, min_segment);
  }
  Place Locate(double tl, const std::vector<Interval>& closed, const StillRuns& runs, double m,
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

  void Resolve(int cam, int window, std::vector<Record> recs);
  void AdvanceResolved(int cam, int through);
  void MakeSamples();
  std::optional<TrackedSample> MakeSample(int w, const Interval& window, const std::vector<Record>& lefts,
                                          const std::vector<Record>& rights);
  // The readings at log time t (log_mutex held), from the rows on both sides
  // of it; false where they are further apart than max_log_gap or t is
  // outside the log. Linear, or with `smooth` as the solver
  // interpolates the log (model::JointTrajectory: cubic Hermite with
  // Catmull-Rom tangents, from the two rows beyond those). A moving arm needs
  // the smooth form: linear between rows 15 ms apart, as a loaded host's
  // stream can be, is off by a millimetre at the tip at 30 rad/s²; a settled
  // one does not, and keeps the linear.
  bool Interpolate(double t, std::vector<double>* readings, bool smooth = false) const {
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
};

// ------------------------------------------------------------------------
// One camera.

namespace {

// The overlay of an examined frame: the foreground mask in red, the
// candidates (yellow, or grey with the reason they are not a tip).
cv::Mat OverlayBase(const cv::Mat& grey, const DetectionTrace& trace) {
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  if (!trace.mask.empty()) out.setTo(cv::Scalar(0, 0, 255), trace.mask);
  for (const Candidate& c : trace.candidates) {
    const cv::Scalar colour = c.rejected ? cv::Scalar(160, 160, 160) : cv::Scalar(0, 255, 255);
    cv::rectangle(out, c.box, colour, 1);
    if (c.rejected) cv::putText(out, c.rejected, c.box.br() + cv::Point(2, 0), cv::FONT_HERSHEY_PLAIN, 0.8, colour);
  }
  return out;
}

}  // namespace

struct CameraState {
  using Record = StreamTracker::Impl::Record;
  StreamTracker::Impl& tracker;
  const int cam;
  const std::string name;
  const Options& o;

  std::deque<Frame> incoming;  // frames the log has not decided yet
  CameraStats stats;
  int frames_outside_log = 0;
  double fps = 0;

  // The open segment.
  bool open = false, learned = false, background_ok = false;
  int segment = -1;
  Interval segment_interval{0, 0};
  std::vector<double> targets;  // learning times, when known in advance
  size_t next_target = 0;
  // With the segment's end unknown (a live stream) and learning over the
  // whole segment: an evenly thinned reservoir of its frames.
  std::vector<std::pair<double, cv::Mat>> reservoir;
  double reservoir_stride = 0, reservoir_next = 0;
  std::unique_ptr<Background> background;

  struct Pending {
    Record record;
    cv::Mat image, grey;
  };
  std::deque<Pending> pending;
  struct Examined {
    Record record;
    cv::Mat overlay;
  };
  std::vector<Examined> window_records;  // of the window being examined
  int window_of_records = -1;
  // tracker.motion: frames of the moving arm by the window that ends their
  // move, and the still tips of resolved windows (their first and last frame
  // times, the segment), to follow the tip from.
  struct MoveFrame {
    int segment;
    double t;
    cv::Mat grey;               // its pixels, or
    std::vector<uint8_t> jpeg;  // the JPEG they are decoded from when its move is followed,
    int rows_from = 0, rows_to = 0;  // rows of it decoded so far into grey
  };
  // A held frame as the follower asks for it (tracker/motion.h): a JPEG's
  // rows are decoded as a fix asks for them, kRowMargin more each side so
  // that the next windows (the other pass's, the fit's) mostly fall within,
  // and again over the union where one does not. Most of a moving frame's
  // rows are then never transformed (docs/PERFORMANCE.md).
  struct HeldRows final : FrameRows {
    static constexpr int kRowMargin = 24;
    HeldRows(CameraState* c, MoveFrame* f, cv::Size s) : camera(c), frame(f), size(s) {}
    cv::Size Size() const override { return size; }
    const cv::Mat* Rows(int y0, int y1) override {
      MoveFrame& f = *frame;
      if (f.jpeg.empty() || (y0 >= f.rows_from && y1 <= f.rows_to)) return &f.grey;
      const bool some = f.rows_to > f.rows_from;
      const int from = std::max(0, (some ? std::min(y0, f.rows_from) : y0) - kRowMargin),
                to = std::min(size.height, (some ? std::max(y1, f.rows_to) : y1) + kRowMargin);
      if (!camera->Decode(f, from, to)) return nullptr;
      return &f.grey;
    }
    CameraState* camera;
    MoveFrame* frame;
    cv::Size size;
  };
  std::map<int, std::vector<MoveFrame>> moves;
  std::vector<std::vector<uint8_t>> jpeg_pool;  // spare JPEG vectors
  JpegDecoder jpeg_decoder;
  int move_frames = 0;
  struct Still {
    int segment;
    double t_first, t_last;
    cv::Point2d tip;
    double grey;  // the tip's grey level: the median over the window of its brightest pixel
    cv::Mat patch;  // the still frames' crops showing the tip, averaged (CV_32F), at `origin`
    cv::Point origin;
  };
  std::map<int, Still> stills;
  Stats::Motion motion_stats;
  double last_tl = -kInf;
  cv::Mat grey_buffer;
  std::vector<cv::Mat> pool;
  std::unique_ptr<TipDetector> detector;  // this camera's, by tracker.cue
  cv::VideoWriter writer;
  std::string overlay_dir;

  CameraState(StreamTracker::Impl& t, int c)
      : tracker(t), cam(c), name(c == 0 ? "left" : "right"), o(t.o), detector(MakeTipDetector(t.o)),
        overlay_dir(t.overlay_dir) {}

  Camera Which() const { return cam == 0 ? Camera::kLeft : Camera::kRight; }

  // Processes every waiting frame the log decides now.
  void Drain() {
    while (!incoming.empty() && Decided(incoming.front())) incoming.pop_front();
  }

  // Processes the frame if the log decides it now (true), else leaves it.
  bool Decided(Frame& f) {
    {
      const double tl = f.t + o.log_offset;
      Place seg, win;
      bool before_log = false, after_log = false;
      {
        std::lock_guard<std::mutex> lock(tracker.log_mutex);
        seg = tracker.Segment(Which(), tl);
        win = tracker.Window(tl);
        before_log = tracker.rows.empty() ? false : tl < tracker.rows.front()[0];
        after_log = tracker.log_ended && !tracker.rows.empty() && tl > tracker.rows.back()[0];
      }
      if (seg.where == Where::kUnknown || win.where == Where::kUnknown) return false;
      frames_outside_log += before_log || after_log;
      Process(f, tl, seg, win);
      return true;
    }
  }

  void Process(Frame& frame, double tl, const Place& seg, const Place& win) {
    last_tl = tl;
    // Segments end before frames of the next begin.
    if (open && (seg.where != Where::kIn || seg.index != segment)) CloseSegment();
    // A window is final for this camera once a frame after it arrives.
    if (window_of_records >= 0 && (win.where != Where::kIn || win.index != window_of_records) && pending.empty())
      ResolveWindow();
    if (win.where == Where::kIn || win.where == Where::kOut) AdvanceResolved(win);
    if (seg.where != Where::kIn) return;
    if (!open) OpenSegment(seg);
    const bool in_window = win.where == Where::kIn;
    // The arm between settled configurations while this camera is still.
    const bool in_move = o.motion.enabled && win.where == Where::kOut;
    const bool learn = WantsToLearn(tl);
    if (!learn && !in_window && !in_move) return;
    if (in_move && !learn && !frame.jpeg.empty()) {
      // Held compressed (StreamTracker::Need::kJpeg), the caller given a
      // spare vector back.
      if (MoveFrame* held = KeepMoving(frame, tl)) {
        held->jpeg.swap(frame.jpeg);
        if (!jpeg_pool.empty()) frame.jpeg.swap(jpeg_pool.back()), jpeg_pool.pop_back();
      }
      frame.jpeg.clear();
      return;
    }
    if (frame.image.empty()) return;  // the driver skipped decoding it (it did not know better)
    cv::Mat& image = frame.image;
    if (grey_buffer.empty() && !pool.empty()) grey_buffer = std::move(pool.back()), pool.pop_back();
    if (image.channels() == 1) {
      // Taken, not copied: the caller's frame gets the spare buffer back to
      // decode the next frame into (a copy and fresh pages cost a sixth of
      // tracking with every frame looked at).
      cv::swap(image, grey_buffer);
    } else {
      cv::cvtColor(image, grey_buffer, cv::COLOR_BGR2GRAY);
    }
    const cv::Mat& learn_image = o.cue == Cue::kColour ? image : grey_buffer;  // the colour cue compares colours
    if (learn) Learn(tl, learn_image);
    if (in_move) {
      if (MoveFrame* held = KeepMoving(frame, tl)) held->grey = std::move(grey_buffer), grey_buffer = cv::Mat();
      return;
    }
    if (!in_window) return;
    Pending p{Record{frame.index, frame.t, win.index, {}, {}, {}, {}}, o.cue == Cue::kColour ? image : grey_buffer,
              grey_buffer};
    if (learned) {
      Examine(p);
    } else if (static_cast<int>(pending.size()) < o.max_buffered_frames) {
      pending.push_back(std::move(p));
      if (o.cue == Cue::kColour) image = cv::Mat();
      grey_buffer = cv::Mat();  // the waiting frame keeps it
    } else {
      p.record.detection.verdict = Verdict::kBufferFull;
      Keep(p.record, cv::Mat());
    }
  }

  // A frame of the moving arm, held until the window after it is resolved:
  // its entry, to which the caller gives the frame's grey image or JPEG;
  // null (counted) if the frame was timed when grabbed, not at its exposure,
  // or the buffer is full.
  MoveFrame* KeepMoving(const Frame& frame, double tl) {
    if (!frame.exposure_time) {
      ++motion_stats.grab_timed;
      return nullptr;
    }
    if (move_frames >= o.motion.max_buffered_frames) {
      ++motion_stats.buffer_full;
      return nullptr;
    }
    int next;
    {
      std::lock_guard<std::mutex> lock(tracker.log_mutex);
      next = CountBefore(tl);
    }
    ++motion_stats.frames;
    ++move_frames;
    std::vector<MoveFrame>& frames = moves[next];
    frames.push_back({segment, frame.t, cv::Mat(), {}});
    return &frames.back();
  }

  // The move that window w ends, once w is resolved: followed from the still
  // tip of window w − 1 to that of w when both were found in this segment,
  // whose background is the one learned (tracker/motion.h).
  void FollowMoves(int w) {
    std::vector<StreamTracker::Impl::MotionPoint> points;
    // Moves before w whose window never resolved here (no frames of it) have
    // no tip to end at.
    for (auto old = moves.begin(); old != moves.end() && old->first < w; old = moves.erase(old)) {
      motion_stats.unanchored += static_cast<int>(old->second.size());
      move_frames -= static_cast<int>(old->second.size());
      for (MoveFrame& f : old->second) Release(f);
    }
    auto it = moves.find(w);
    if (it != moves.end()) {
      std::vector<MoveFrame>& frames = it->second;
      const auto before = stills.find(w - 1), after = stills.find(w);
      const bool anchored = background_ok && before != stills.end() && after != stills.end() &&
                            before->second.segment == segment && after->second.segment == segment;
      std::vector<HeldRows> held;
      std::vector<double> times;
      held.reserve(frames.size());
      for (MoveFrame& f : frames)
        if (!(anchored && f.segment == segment)) {
          ++motion_stats.unanchored;
        } else {
          held.emplace_back(this, &f, background->Image().size()), times.push_back(f.t);
        }
      std::vector<FrameRows*> greys;
      for (HeldRows& h : held) greys.push_back(&h);
      if (!greys.empty()) {
        const Still &b = before->second, &a = after->second;
        const std::vector<MotionFix> fixes =
            FollowMove(greys, times, background->Image(), {b.tip, b.t_last, b.grey, b.patch, b.origin},
                       {a.tip, a.t_first, a.grey, a.patch, a.origin}, o);
        for (size_t i = 0; i < fixes.size(); ++i) switch (fixes[i].status) {
            case MotionFix::Status::kFound:
              ++motion_stats.found;
              points.push_back({times[i], fixes[i].u, fixes[i].v, fixes[i].streak, fixes[i].residual, fixes[i].detected,
                                fixes[i].at_still});
              motion_stats.detected += fixes[i].detected;
              break;
            case MotionFix::Status::kLost: ++motion_stats.lost; break;
            case MotionFix::Status::kBlurred: ++motion_stats.blurred; break;
            case MotionFix::Status::kTouched: ++motion_stats.touched; break;
            case MotionFix::Status::kDisagree: ++motion_stats.disagree; break;
            case MotionFix::Status::kUnfitted: ++motion_stats.unfitted; break;
          }
      }
      for (MoveFrame& f : frames) Release(f);
      move_frames -= static_cast<int>(frames.size());
      moves.erase(it);
    }
    stills.erase(stills.begin(), stills.lower_bound(w));  // only w is needed for the next move
    tracker.KeepMove(cam, w, std::move(points));
  }

  // Rows [from, to) of a held frame's pixels, decoded from its JPEG into a
  // spare buffer; false, with the tracker's error set, if that JPEG cannot
  // be read (as the source fails on a frame it cannot decode).
  bool Decode(MoveFrame& f, int from, int to) {
    if (f.grey.empty() && !pool.empty()) f.grey = std::move(pool.back()), pool.pop_back();
    if (jpeg_decoder.Decode(f.jpeg.data(), f.jpeg.size(), Pixels::kGrey, 0, 0, &f.grey, nullptr, from, to)) {
      f.rows_from = from, f.rows_to = to;
      return true;
    }
    std::lock_guard<std::mutex> lock(tracker.out_mutex);
    if (tracker.error.empty())
      tracker.error = name + ": the frame at " + FormatFixed(f.t) + " s cannot be decoded (corrupt video?).";
    return false;
  }
  // A held frame's buffers back to the pools.
  void Release(MoveFrame& f) {
    if (!f.grey.empty()) pool.push_back(std::move(f.grey));
    if (f.jpeg.capacity()) jpeg_pool.push_back(std::move(f.jpeg));
  }

  bool WantsToLearn(double tl) const {
    if (learned) return false;
    if (!targets.empty()) return next_target < targets.size() && tl >= targets[next_target];
    return tl >= reservoir_next;
  }

  void OpenSegment(const Place& seg) {
    segment = seg.index;
    segment_interval = seg.interval;
    open = true, learned = false, background_ok = false;
    targets.clear(), next_target = 0;
    reservoir.clear();
    const Interval& s = seg.interval;
    const bool whole = !(o.learning_time > 0);
    if (!whole || std::isfinite(s.end)) {
      const double learn_end = whole ? s.end : std::min(s.end, s.begin + o.learning_time);
      for (int i = 0; i < o.background_frames; ++i)
        targets.push_back(s.begin + (learn_end - s.begin) * i / (o.background_frames - 1));
    } else {
      // The segment's end is not known yet: every frame at first, thinned to
      // every other whenever twice the frames needed are held.
      reservoir_stride = 0, reservoir_next = -kInf;
    }
    background = MakeBackground(o.background, o.background_frames);
    ++stats.segments;
  }

  void Learn(double tl, const cv::Mat& image) {
    if (!targets.empty()) {
      background->Learn(image);
      while (next_target < targets.size() && targets[next_target] <= tl) ++next_target;
      if (next_target == targets.size()) EndLearning();
      return;
    }
    reservoir.emplace_back(tl, image.clone());
    reservoir_next = tl + reservoir_stride;
    if (static_cast<int>(reservoir.size()) >= 2 * o.background_frames) {
      std::vector<std::pair<double, cv::Mat>> kept;
      for (size_t i = 0; i < reservoir.size(); i += 2) kept.push_back(std::move(reservoir[i]));
      reservoir = std::move(kept);
      reservoir_stride = std::max(2 * reservoir_stride, reservoir.size() > 1 ? reservoir[1].first - reservoir[0].first : 0.0);
      reservoir_next = reservoir.back().first + reservoir_stride;
    }
  }

  void EndLearning() {
    if (!reservoir.empty()) {
      // Evenly spread over what the reservoir holds.
      const int n = std::min<int>(o.background_frames, static_cast<int>(reservoir.size()));
      for (int i = 0; i < n; ++i) {
        const size_t k = n == 1 ? 0 : static_cast<size_t>(std::lround(i * (reservoir.size() - 1.0) / (n - 1)));
        background->Learn(reservoir[k].second);
      }
      reservoir.clear();
    }
    learned = true;
    background_ok = background->Finish();
    if (!background_ok) ++stats.segments_without_background;
    {
      std::lock_guard<std::mutex> lock(tracker.out_mutex);
      tracker.backgrounds.push_back({name, segment, segment_interval.begin,
                                     std::isfinite(segment_interval.end) ? segment_interval.end : last_tl,
                                     background->Learned(), background_ok ? background->Image().clone() : cv::Mat()});
    }
    for (Pending& p : pending) {
      Examine(p);
      pool.push_back(std::move(p.grey));  // reused by the next segment's waiting frames
    }
    pending.clear();
  }

  void CloseSegment() {
    if (open && !learned) EndLearning();
    open = false;
  }

  void Examine(Pending& p) {
    DetectionTrace trace;
    const bool overlay = !overlay_dir.empty();
    if (!background_ok) {
      p.record.detection.verdict = Verdict::kNoBackground;
    } else {
      p.record.detection = detector->Detect(p.image, p.grey, background->Image(), overlay ? &trace : nullptr);
      if (p.record.detection.verdict == Verdict::kFound) {
        const Tip& t = p.record.detection.tips.front();
        p.record.crop_centre = {static_cast<int>(std::lround(t.u)), static_cast<int>(std::lround(t.v))};
        const cv::Rect box = cv::Rect(p.record.crop_centre - cv::Point(kTipCrop / 2, kTipCrop / 2), cv::Size(kTipCrop, kTipCrop)) &
                             cv::Rect(0, 0, p.grey.cols, p.grey.rows);
        p.record.crop = p.grey(box).clone();
        p.record.crop_origin = box.tl();
      }
    }
    Keep(p.record, overlay ? OverlayBase(p.grey, trace) : cv::Mat());
  }

  // Frames arrive in order, so a window is complete when the next one starts.
  void Keep(const Record& r, cv::Mat overlay) {
    if (!window_records.empty() && window_of_records != r.window) ResolveWindow();
    window_of_records = r.window;
    window_records.push_back({r, std::move(overlay)});
  }

  // Which tip-shaped blob is the tip: the one that stays still, found in the
  // most frames of the window (within still_radius). A second blob as still
  // and as frequent makes the window ambiguous; frames whose blobs are all
  // elsewhere saw something moving, not the tip.
  void ResolveWindow() {
    if (window_records.empty()) {
      window_of_records = -1;
      return;
    }
    struct Ref {
      size_t frame;
      const Tip* tip;
    };
    std::vector<Ref> tips;
    for (size_t k = 0; k < window_records.size(); ++k)
      for (const Tip& t : window_records[k].record.detection.tips) tips.push_back({k, &t});
    auto support = [&](const Tip& c) {
      std::vector<char> seen(window_records.size(), 0);
      for (const Ref& r : tips)
        if (std::hypot(r.tip->u - c.u, r.tip->v - c.v) <= o.still_radius) seen[r.frame] = 1;
      return std::count(seen.begin(), seen.end(), 1);
    };
    const Tip* best = nullptr;
    long best_support = 0;
    std::vector<long> supports;
    for (const Ref& r : tips) {
      supports.push_back(support(*r.tip));
      if (supports.back() > best_support || (supports.back() == best_support && r.tip->score > best->score))
        best = r.tip, best_support = supports.back();
    }
    bool ambiguous = false;
    for (size_t i = 0; i < tips.size() && best; ++i)
      ambiguous = ambiguous || (std::hypot(tips[i].tip->u - best->u, tips[i].tip->v - best->v) > 3 * o.still_radius &&
                                supports[i] >= std::max<long>(o.min_detections, (best_support + 1) / 2));
    const Tip still = best ? *best : Tip();  // `best` points into the records cleared below
    if (o.motion.enabled && best && !ambiguous && best_support >= o.min_detections) {
      double first = kInf, last = -kInf;
      std::vector<double> peaks;
      // The frames whose crop shows the still tip: their tips' median is
      // where it is, and the crops of those within kStillCrop of it, at one
      // crop origin (the most frequent), averaged, are the moves' template,
      // centred on those frames' mean tip. One frame's crop carried its own
      // sensor noise, and its centre another frame's tip: each an error every
      // frame of the move placed by it shares.
      std::vector<const Record*> showing;
      std::vector<double> us, vs;
      for (const Examined& e : window_records) {
        first = std::min(first, e.record.t), last = std::max(last, e.record.t);
        if (e.record.crop.empty()) continue;
        const cv::Point c = e.record.crop_origin;
        const cv::Rect near = cv::Rect(cv::Point(static_cast<int>(std::lround(still.u)) - 2,
                                                 static_cast<int>(std::lround(still.v)) - 2) - c, cv::Size(5, 5)) &
                              cv::Rect(0, 0, e.record.crop.cols, e.record.crop.rows);
        double peak = 0;
        if (near.area() > 0) cv::minMaxLoc(e.record.crop(near), nullptr, &peak);
        if (peak > 0) peaks.push_back(peak);
        const Tip& t = e.record.detection.tips.front();  // the crop's centre
        if (std::hypot(t.u - still.u, t.v - still.v) > o.still_radius) continue;
        showing.push_back(&e.record), us.push_back(t.u), vs.push_back(t.v);
      }
      Still& kept = stills[window_of_records];
      kept = {segment, first, last, cv::Point2d(still.u, still.v), peaks.empty() ? 255.0 : Median(peaks), {}, {}};
      if (!showing.empty()) {
        const cv::Point2d median(Median(us), Median(vs));
        std::map<std::pair<int, int>, std::vector<const Record*>> by_origin;
        for (const Record* r : showing) {
          const Tip& t = r->detection.tips.front();
          if (std::hypot(t.u - median.x, t.v - median.y) <= kStillCrop)
            by_origin[{r->crop_origin.x, r->crop_origin.y}].push_back(r);
        }
        const std::vector<const Record*>* most = nullptr;
        for (const auto& [origin, records] : by_origin)
          if (!most || records.size() > most->size()) most = &records;
        if (most) {
          cv::Mat sum = cv::Mat::zeros(most->front()->crop.size(), CV_32F);
          cv::Point2d at(0, 0);
          int n = 0;
          for (const Record* r : *most) {
            if (r->crop.size() != sum.size()) continue;  // clipped at the border otherwise
            cv::accumulate(r->crop, sum);
            at += cv::Point2d(r->detection.tips.front().u, r->detection.tips.front().v), ++n;
          }
          kept.patch = sum / n, kept.origin = most->front()->crop_origin, kept.tip = at / n;
        }
      }
    }
    std::vector<Record> resolved;
    for (Examined& e : window_records) {
      Detection& d = e.record.detection;
      stats.crowded += d.tips.size() > 1;
      if (d.verdict == Verdict::kFound) {
        const Tip* nearest = nullptr;
        auto distance = [&](const Tip& t) { return std::hypot(t.u - still.u, t.v - still.v); };
        for (const Tip& t : d.tips)
          if (distance(t) <= o.still_radius && (!nearest || distance(t) < distance(*nearest))) nearest = &t;
        if (ambiguous) d.verdict = Verdict::kAmbiguous;
        else if (!nearest) d.verdict = Verdict::kMoving;
        else d.tip = *nearest;
        // Keep the crop only if it shows the tip taken.
        if (d.verdict != Verdict::kFound ||
            std::hypot(d.tip.u - e.record.crop_centre.x, d.tip.v - e.record.crop_centre.y) > 2)
          e.record.crop.release();
      }
      ++stats.examined;
      ++stats.verdicts[static_cast<int>(d.verdict)];
      if (!e.overlay.empty()) WriteOverlay(e);
      d.tips.clear();
      d.tips.shrink_to_fit();
      resolved.push_back(e.record);
    }
    const int w = window_of_records;
    window_records.clear();
    window_of_records = -1;
    tracker.Resolve(cam, w, std::move(resolved));
    if (o.motion.enabled) FollowMoves(w);
  }

  // Windows wholly before the latest decided frame are final for this
  // camera, unless frames of them still wait for a background.
  void AdvanceResolved(const Place& win) {
    int through;
    {
      std::lock_guard<std::mutex> lock(tracker.log_mutex);
      through = win.where == Where::kIn ? win.index : CountBefore(last_tl);
    }
    if (!pending.empty()) through = std::min(through, pending.front().record.window);
    if (window_of_records >= 0) through = std::min(through, window_of_records);
    tracker.AdvanceResolved(cam, through);
  }
  // Closed windows that end before tl (log_mutex held).
  int CountBefore(double tl) const {
    int n = 0;
    for (const Interval& r : tracker.all_runs.closed())
      if (r.end - r.begin > 2 * o.settle_margin && r.end - o.settle_margin < tl) ++n;
    return n;
  }

  bool finished = false;  // by EndOfFrames or Finish
  void Finish() {
    if (finished) return;
    finished = true;
    Drain();
    // What the log never decided is outside it.
    for (Frame& f : incoming) {
      ++frames_outside_log;
      (void)f;
    }
    incoming.clear();
    if (open) CloseSegment();
    ResolveWindow();
    // Moves after the last window have no tip to end at.
    for (auto& [w, frames] : moves) motion_stats.unanchored += static_cast<int>(frames.size());
    moves.clear();
  }

  void WriteOverlay(Examined& e) {
    if (overlay_dir.empty()) return;
    if (!writer.isOpened()) {
      const std::string path = (std::filesystem::path(overlay_dir) / (name + "_overlay.avi")).string();
      if (!writer.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps > 0 ? fps : 10, e.overlay.size(), true)) {
        std::lock_guard<std::mutex> lock(tracker.out_mutex);
        if (tracker.error.empty()) tracker.error = path + ": cannot write the overlay video.";
        overlay_dir.clear();
        return;
      }
    }
    const Detection& d = e.record.detection;
    if (d.verdict == Verdict::kFound) {
      const cv::Point p(static_cast<int>(std::lround(d.tip.u * 16)), static_cast<int>(std::lround(d.tip.v * 16)));
      cv::circle(e.overlay, p, 8 * 16, cv::Scalar(0, 255, 0), 1, cv::LINE_AA, 4);
    }
    std::ostringstream text;
    text.precision(3);
    text << std::fixed << name << "  frame " << e.record.frame << "  t " << e.record.t << " s  configuration "
         << e.record.window << ": " << VerdictName(d.verdict);
    if (d.verdict == Verdict::kFound) text << "  q " << d.tip.quality;
    cv::rectangle(e.overlay, cv::Rect(0, 0, e.overlay.cols, 18), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(e.overlay, text.str(), cv::Point(4, 13), cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    writer << e.overlay;
  }
};

// ------------------------------------------------------------------------

StreamTracker::Impl::Impl(const model::RigLayout& l, const Options& options, const std::string& overlay)
    : layout(l), o(options), overlay_dir(overlay),
      all_runs([&] {
        std::vector<int> cols;
        for (int c = 1; c <= l.NumReadings(); ++c) cols.push_back(c);
        return cols;
      }(), options.settle_tolerance, options.settle_time, options.max_log_gap),
      right_runs({l.NumJoints() + 1}, options.settle_tolerance, std::min(0.2, options.settle_time), options.max_log_gap),
      left_runs({l.NumJoints() + 2}, options.settle_tolerance, std::min(0.2, options.settle_time), options.max_log_gap),
      min_segment(std::min(0.2, options.settle_time)) {
  cams[0] = std::make_unique<CameraState>(*this, 0);
  cams[1] = std::make_unique<CameraState>(*this, 1);
}

StreamTracker::Impl::~Impl() = default;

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
    const double m = o.settle_margin;
    for (const Interval& r : all_runs.closed())
      if (r.end - r.begin > 2 * m) windows.push_back({r.begin + m, r.end - m});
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

// One sample per settled window: the medians of its paired detections
// (out_mutex held).
std::optional<TrackedSample> StreamTracker::Impl::MakeSample(int w, const Interval& window,
                                                             const std::vector<Record>& lefts,
                                                             const std::vector<Record>& rights) {
  const int n = layout.NumJoints();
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
  // Pairing: each examined left frame with the nearest examined right frame
  // within pair_tolerance (records are in time order).
  struct Pair {
    const Record *l, *r;
    std::vector<double> readings;
  };
  std::vector<Pair> pairs;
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
    Pair p{&l, &r, {}};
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
  auto count_found = [](const std::vector<Record>& records) {
    return std::count_if(records.begin(), records.end(),
                         [](const Record& r) { return r.detection.verdict == Verdict::kFound; });
  };
  auto summary = [](const std::string& camera, const std::vector<Record>& records) {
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
  };
  const double found_left = static_cast<double>(count_found(lefts)) / std::max<size_t>(1, lefts.size());
  const double found_right = static_cast<double>(count_found(rights)) / std::max<size_t>(1, rights.size());
  if (std::min(found_left, found_right) < o.min_found_fraction) {
    auto blank = [](const std::vector<Record>& records) {
      return !records.empty() && std::all_of(records.begin(), records.end(), [](const Record& r) {
        return r.detection.verdict == Verdict::kNoForeground;
      });
    };
    const bool hidden = blank(lefts) || blank(rights);
    const std::string why =
        hidden ? "no frame shows anything tip-like against the background: the tip is hidden, or, if the arm "
                 "stood still for as long as the camera did, the background holds the tip (keep the head still "
                 "while the arm visits several configurations)"
               : "the tip is found in too few of its frames (min_found_fraction " + FormatFixed(o.min_found_fraction) +
                     "), so it is likely partly hidden";
    const bool left_worse = found_left <= found_right;
    const std::vector<Record>& worse = left_worse ? lefts : rights;
    drop(std::string(hidden ? "hidden" : "partly hidden") + ": " + (left_worse ? "left" : "right") + " tip in " +
             std::to_string(count_found(worse)) + " of " + std::to_string(worse.size()) + " frames",
         why + "; " + summary("left", lefts) + ", " + summary("right", rights));
    return std::nullopt;
  }
  if (static_cast<int>(pairs.size()) < o.min_detections) {
    drop("too few frame pairs (" + std::to_string(pairs.size()) + " of " + std::to_string(o.min_detections) + ")",
         std::to_string(pairs.size()) + " frame pairs with the tip in both images, " +
             std::to_string(o.min_detections) + " needed; " + summary("left", lefts) + ", " + summary("right", rights));
    return std::nullopt;
  }
  TrackedSample s;
  s.configuration = w;
  s.detections = static_cast<int>(pairs.size());
  s.sample.readings.resize(n + 2);
  for (int c = 0; c < n + 2; ++c) {
    std::vector<double> v;
    for (const Pair& p : pairs) v.push_back(p.readings[c]);
    s.sample.readings[c] = Median(v);
  }
  std::vector<double> t, ul, vl, ur, vr, ql, qr;
  for (const Pair& p : pairs) {
    t.push_back(0.5 * (p.l->t + p.r->t));
    ul.push_back(p.l->detection.tip.u), vl.push_back(p.l->detection.tip.v), ql.push_back(p.l->detection.tip.quality);
    ur.push_back(p.r->detection.tip.u), vr.push_back(p.r->detection.tip.v), qr.push_back(p.r->detection.tip.quality);
  }
  s.t = Median(t);
  s.sample.u_left = Median(ul), s.sample.v_left = Median(vl);
  s.sample.u_right = Median(ur), s.sample.v_right = Median(vr);
  s.quality_left = Median(ql), s.quality_right = Median(qr);
  std::vector<double> dl, dr;
  for (const Pair& p : pairs) {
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
  for (const Pair& p : pairs)
    if (!p.l->crop.empty() && !p.r->crop.empty()) {
      s.thumb_left = p.l->crop, s.thumb_right = p.r->crop;
      break;
    }
  if (std::max(s.spread_left, s.spread_right) > o.max_spread) {
    drop("detections disagree (spread " + FormatFixed(std::max(s.spread_left, s.spread_right)) + " px)",
         "its detections disagree (spread " + FormatFixed(s.spread_left) + " px left, " + FormatFixed(s.spread_right) +
             " px right; max_spread " + FormatFixed(o.max_spread) + "): the tip moved, or something else was taken for it");
    return std::nullopt;
  }
  return s;
}

// ------------------------------------------------------------------------

std::vector<std::pair<double, double>> SettledWindows(const std::vector<std::vector<double>>& rows,
                                                      const model::RigLayout& layout, const Options& o) {
  std::vector<int> cols;
  for (int c = 1; c <= layout.NumReadings(); ++c) cols.push_back(c);
  StillRuns runs(cols, o.settle_tolerance, o.settle_time, o.max_log_gap);
  std::vector<std::vector<double>> seen;
  for (const auto& row : rows) {
    seen.push_back(row);
    runs.Add(seen);
  }
  if (!seen.empty()) runs.End(seen);
  std::vector<std::pair<double, double>> out;
  for (const Interval& r : runs.closed())
    if (r.end - r.begin > 2 * o.settle_margin) out.emplace_back(r.begin + o.settle_margin, r.end - o.settle_margin);
  return out;
}

StreamTracker::StreamTracker(const model::RigLayout& layout, const Options& options, const std::string& overlay_dir)
    : impl_(std::make_unique<Impl>(layout, options, overlay_dir)) {}
StreamTracker::~StreamTracker() = default;

bool StreamTracker::PushReadings(double t, const std::vector<double>& readings, std::string* error) {
  Impl& m = *impl_;
  if (static_cast<int>(readings.size()) != m.layout.NumReadings()) {
    *error = "a joint reading needs " + std::to_string(m.layout.NumReadings()) + " values, not " +
             std::to_string(readings.size());
    return false;
  }
  std::lock_guard<std::mutex> lock(m.log_mutex);
  if (!std::isfinite(t) || (!m.rows.empty() && !(t > m.rows.back()[0]))) {
    *error = "joint readings must come in increasing time (" + FormatFixed(t) + " s after " +
             FormatFixed(m.rows.empty() ? 0 : m.rows.back()[0]) + " s)";
    return false;
  }
  for (double v : readings)
    if (!std::isfinite(v)) {
      *error = "a joint reading at " + FormatFixed(t) + " s is not a finite number";
      return false;
    }
  std::vector<double> row{t};
  row.insert(row.end(), readings.begin(), readings.end());
  if (m.rows.empty()) m.log_start = t;
  m.rows.push_back(std::move(row));
  m.all_runs.Add(m.rows), m.right_runs.Add(m.rows), m.left_runs.Add(m.rows);
  return true;
}

void StreamTracker::EndOfReadings() {
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.log_mutex);
  if (m.log_ended) return;
  m.log_ended = true;
  if (m.rows.empty()) return;
  m.all_runs.End(m.rows), m.right_runs.End(m.rows), m.left_runs.End(m.rows);
}

StreamTracker::Need StreamTracker::Wants(Camera camera, double t) const {
  const Impl& m = *impl_;
  const CameraState& c = *m.cams[static_cast<int>(camera)];
  const double tl = t + m.o.log_offset;
  std::lock_guard<std::mutex> lock(m.log_mutex);
  const Place seg = m.Segment(camera, tl), win = m.Window(tl);
  if (seg.where == Where::kUnknown || win.where == Where::kUnknown) return Need::kPixels;
  if (seg.where != Where::kIn) return Need::kNothing;
  if (win.where == Where::kIn) return Need::kPixels;
  // Learning: the camera's open segment's next target, or a new segment.
  if (!c.open || c.segment != seg.index || c.WantsToLearn(tl)) return Need::kPixels;
  return m.o.motion.enabled && win.where == Where::kOut ? Need::kJpeg : Need::kNothing;
}

void StreamTracker::PushFrame(Camera camera, Frame& frame) {
  CameraState& c = *impl_->cams[static_cast<int>(camera)];
  ++c.stats.frames;
  c.Drain();
  if (c.incoming.empty() && c.Decided(frame)) return;  // processed in place: frame.image may now be another buffer
  c.incoming.push_back(std::move(frame));
  frame = Frame();
}

void StreamTracker::SetFps(Camera camera, double fps) { impl_->cams[static_cast<int>(camera)]->fps = fps; }

bool StreamTracker::EndOfFrames(Camera camera) {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.log_mutex);
    if (!m.log_ended) return false;
  }
  CameraState& c = *m.cams[static_cast<int>(camera)];
  c.Finish();
  // The spare frame buffers (a segment's worth) are freed here, in parallel,
  // rather than when the tracker is destroyed.
  c.pool.clear(), c.pool.shrink_to_fit();
  c.grey_buffer.release();
  return true;
}

void StreamTracker::Finish() {
  Impl& m = *impl_;
  EndOfReadings();
  for (auto& c : m.cams) c->Finish();
  for (int cam = 0; cam < 2; ++cam) m.AdvanceResolved(cam, std::numeric_limits<int>::max());
  std::lock_guard<std::mutex> lock(m.out_mutex);
  m.followed[0].clear(), m.followed[1].clear();  // a move one camera never reached
  m.stats.left = m.cams[0]->stats;
  m.stats.right = m.cams[1]->stats;
  m.stats.frames_outside_log = m.cams[0]->frames_outside_log + m.cams[1]->frames_outside_log;
}

void StreamTracker::Stop() {
  std::lock_guard<std::mutex> lock(impl_->out_mutex);
  impl_->stats.stopped = true;
}

std::vector<TrackedSample> StreamTracker::TakeSamples() {
  std::lock_guard<std::mutex> lock(impl_->out_mutex);
  std::vector<TrackedSample> out = std::move(impl_->ready);
  impl_->ready.clear();
  return out;
}

Stats StreamTracker::GetStats() const {
  const Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.out_mutex);
  Stats s = m.stats;
  s.log_start = m.log_start;
  s.left = m.cams[0]->stats;
  s.right = m.cams[1]->stats;
  for (const auto& c : m.cams) {
    const Stats::Motion& f = c->motion_stats;
    s.motion.frames += f.frames, s.motion.unanchored += f.unanchored, s.motion.buffer_full += f.buffer_full;
    s.motion.grab_timed += f.grab_timed;
    s.motion.found += f.found, s.motion.lost += f.lost, s.motion.blurred += f.blurred, s.motion.disagree += f.disagree;
    s.motion.touched += f.touched, s.motion.unfitted += f.unfitted, s.motion.detected += f.detected;
  }
  s.frames_outside_log = m.cams[0]->frames_outside_log + m.cams[1]->frames_outside_log;
  return s;
}

std::vector<SegmentBackground> StreamTracker::Backgrounds() const {
  std::lock_guard<std::mutex> lock(impl_->out_mutex);
  std::vector<SegmentBackground> out;
  for (const char* cam : {"left", "right"})
    for (const SegmentBackground& b : impl_->backgrounds)
      if (b.camera == cam) out.push_back(b);
  return out;
}

std::string StreamTracker::Error() const {
  std::lock_guard<std::mutex> lock(impl_->out_mutex);
  return impl_->error;
}

double StreamTracker::LogEnd() const {
  std::lock_guard<std::mutex> lock(impl_->log_mutex);
  return impl_->rows.empty() ? -kInf : impl_->rows.back()[0];
}

}  // namespace autocal::tracker
