// The parts of the stream tracker (stream.h) that its files share: the log's
// still runs and settled windows (stream_log.cc), one camera's frames
// (stream_camera.cc), the pairing of both cameras' records into samples
// (stream_samples.cc). Private to tracker/.
#pragma once

#include <atomic>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "tracker/background.h"
#include "tracker/detect.h"
#include "tracker/jpeg.h"
#include "tracker/motion.h"
#include "tracker/stream.h"

namespace autocal::tracker::stream {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLookBack = 0.025;  // s: a reading is still when within tolerance of its value this long before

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

// The runs at least 2·margin long, trimmed by margin at both ends.
std::vector<Interval> Trimmed(const std::vector<Interval>& runs, double margin);
// The log rows' columns of every reading (column 0 is the time).
std::vector<int> ReadingColumns(const model::RigLayout& layout);

struct CameraState;

}  // namespace autocal::tracker::stream

namespace autocal::tracker {

struct StreamTracker::Impl {
  model::Rig rig;  // the nominal rig: its layout, and the cameras' lenses (LensOf)
  Options o;
  std::string overlay_dir;

  // The log, shared by both cameras.
  mutable std::mutex log_mutex;
  std::vector<std::vector<double>> rows;  // t, readings…
  stream::StillRuns all_runs, right_runs, left_runs;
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

  std::unique_ptr<stream::CameraState> cams[2];

  // tracker.motion: each camera's followed moves, by the index of the window
  // that ends them (out_mutex), until the other camera's is in.
  struct MotionPoint {
    double t = 0;  // video clock
    double u = 0, v = 0, streak = 0, residual = 0;
    bool detected = false;  // placed by the settled detector
    bool at_still = false;  // at a still tip of its move (motion.still_radius)
  };
  std::map<int, std::vector<MotionPoint>> followed[2];

  Impl(const model::Rig& rig, const Options& options, const std::string& overlay);
  ~Impl();
  // A camera's tip through the move before window w (empty when it could
  // not be followed); pairs it with the other camera's once both are in.
  void KeepMove(int cam, int w, std::vector<MotionPoint> points);
  // One sample per left point with the right track on both sides of its time
  // (out_mutex held).
  void PairMove(int w, const std::vector<MotionPoint>& lefts, const std::vector<MotionPoint>& rights);

  // The settled windows closed so far: the qualified runs of every reading,
  // trimmed by settle_margin at both ends (log_mutex held).
  std::vector<stream::Interval> Windows() const;
  // Where a log time falls among the settled windows (log_mutex held).
  stream::Place Window(double tl) const;
  // A camera's still segments (no margin).
  stream::Place Segment(Camera cam, double tl) const;
  // Where tl falls among `closed` and the run `runs` holds open, each
  // trimmed by m and at least min_time long.
  stream::Place Locate(double tl, const std::vector<stream::Interval>& closed, const stream::StillRuns& runs, double m,
                       double min_time) const;

  void Resolve(int cam, int window, std::vector<Record> recs);
  void AdvanceResolved(int cam, int through);
  void MakeSamples();
  struct FramePair {
    const Record *l, *r;
    std::vector<double> readings;  // the log's at their mean time
  };
  std::vector<FramePair> PairRecords(const std::vector<Record>& lefts, const std::vector<Record>& rights);
  TrackedSample MedianSample(int w, const std::vector<FramePair>& pairs) const;
  std::optional<TrackedSample> MakeSample(int w, const stream::Interval& window, const std::vector<Record>& lefts,
                                          const std::vector<Record>& rights);
  // The readings at log time t (log_mutex held), from the rows on both sides
  // of it; false where they are further apart than max_log_gap or t is
  // outside the log. Linear, or with `smooth` as the solver
  // interpolates the log (model::JointTrajectory: cubic Hermite with
  // Catmull-Rom tangents, from the two rows beyond those). A moving arm needs
  // the smooth form: linear between rows 15 ms apart, as a loaded host's
  // stream can be, is off by a millimetre at the tip at 30 rad/s²; a settled
  // one does not, and keeps the linear.
  bool Interpolate(double t, std::vector<double>* readings, bool smooth = false) const;
};

}  // namespace autocal::tracker

namespace autocal::tracker::stream {

// One camera's frames: segments and their backgrounds, examined frames,
// records resolved per window.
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
  struct HeldRows;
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
  cv::Mat lit;  // the background as the frame being examined is lit (LitBackground)
  std::vector<cv::Mat> pool;
  std::optional<Lens> lens;                // this camera's (LensOf)
  std::unique_ptr<TipDetector> detector;  // this camera's, by tracker.cue
  cv::VideoWriter writer;
  std::string overlay_dir;

  CameraState(StreamTracker::Impl& t, int c)
      : tracker(t), cam(c), name(c == 0 ? "left" : "right"), o(t.o),
        lens(LensOf(t.rig, name)),
        detector(MakeTipDetector(t.o, lens ? &*lens : nullptr)),
        overlay_dir(t.overlay_dir) {}

  Camera Which() const { return cam == 0 ? Camera::kLeft : Camera::kRight; }

  // Processes every waiting frame the log decides now.
  void Drain();

  // Processes the frame if the log decides it now (true), else leaves it.
  bool Decided(Frame& f);

  void Process(Frame& frame, double tl, const Place& seg, const Place& win);

  // A frame of the moving arm, held until the window after it is resolved:
  // its entry, to which the caller gives the frame's grey image or JPEG;
  // null (counted) if the frame was timed when grabbed, not at its exposure,
  // or the buffer is full.
  MoveFrame* KeepMoving(const Frame& frame, double tl);

  // The move that window w ends, once w is resolved: followed from the still
  // tip of window w − 1 to that of w when both were found in this segment,
  // whose background is the one learned (tracker/motion.h).
  void FollowMoves(int w);

  // Rows [from, to) of a held frame's pixels, decoded from its JPEG into a
  // spare buffer; false, with the tracker's error set, if that JPEG cannot
  // be read (as the source fails on a frame it cannot decode).
  bool Decode(MoveFrame& f, int from, int to);
  // A held frame's buffers back to the pools.
  void Release(MoveFrame& f);

  bool WantsToLearn(double tl) const;

  void OpenSegment(const Place& seg);
  // Where learning a segment's background over [s.begin, learn_end] must end
  // for the settled frames that wait for it to fit the buffer (90 % of
  // max_buffered_frames at the camera's frame rate); learn_end when they fit.
  double LearnEndThatFits(const Interval& s, double learn_end) const;

  void Learn(double tl, const cv::Mat& image);

  void EndLearning();

  void CloseSegment();

  void Examine(Pending& p);

  // Frames arrive in order, so a window is complete when the next one starts.
  void Keep(const Record& r, cv::Mat overlay);

  // Which tip-shaped blob is the tip: the one that stays still, found in the
  // most frames of the window (within still_radius). A second blob as still
  // and as frequent makes the window ambiguous; frames whose blobs are all
  // elsewhere saw something moving, not the tip.
  void ResolveWindow();
  // The tip of the window being resolved (null when no frame has one), its
  // support (the frames that show it), and whether another is as well
  // supported elsewhere.
  const Tip* ChooseStill(bool* ambiguous, long* support) const;
  // For the moves on both sides: the window's still tip, its grey level and
  // its template (tracker.motion).
  void KeepStill(const Tip& still);

  // Windows wholly before the latest decided frame are final for this
  // camera, unless frames of them still wait for a background.
  void AdvanceResolved(const Place& win);
  // Closed windows that end before tl (log_mutex held).
  int CountBefore(double tl) const;

  bool finished = false;  // by EndOfFrames or Finish
  void Finish();

  void WriteOverlay(Examined& e);
};

}  // namespace autocal::tracker::stream
