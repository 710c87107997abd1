#include "tracker/tracker.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tracker/source.h"
#include "tracker/table.h"

namespace autocal::tracker {
namespace {

struct Interval {
  double begin, end;
};

// Runs of log rows in which the given readings stay still: every reading
// within `tol` of its value 25 ms earlier, and no gap in the log.
std::vector<Interval> StillIntervals(const Table& log, const std::vector<int>& cols, double tol, double min_time,
                                     double max_gap) {
  std::vector<Interval> out;
  const auto& r = log.rows;
  int start = -1;
  size_t j = 0, after_gap = 0;  // the first row after the latest gap
  for (size_t i = 0; i < r.size(); ++i) {
    if (i > 0 && r[i][0] - r[i - 1][0] > max_gap) after_gap = i;
    while (j + 1 < i && r[i][0] - r[j + 1][0] >= 0.025) ++j;
    const size_t back = j;  // the latest row at least 25 ms earlier, if any
    bool still = back < i && back >= after_gap && r[i][0] - r[back][0] >= 0.025;
    for (int c : cols) still = still && std::abs(r[i][c] - r[back][c]) <= tol;
    if (still && start < 0) start = static_cast<int>(back);
    if ((!still || i + 1 == r.size()) && start >= 0) {
      const double b = r[start][0], e = r[still ? i : i - 1][0];
      if (e - b >= min_time) out.push_back({b, e});
      start = -1;
    }
  }
  return out;
}

// The log's readings at time t (log clock), linear between the bracketing
// rows; false where the rows are further apart than max_gap or t is outside.
bool Interpolate(const Table& log, double t, double max_gap, std::vector<double>* readings) {
  const auto& r = log.rows;
  auto it = std::lower_bound(r.begin(), r.end(), t, [](const std::vector<double>& row, double x) { return row[0] < x; });
  if (it == r.end()) return false;
  if ((*it)[0] == t) {
    readings->assign(it->begin() + 1, it->end());
    return true;
  }
  if (it == r.begin()) return false;
  const auto& a = *(it - 1);
  const auto& b = *it;
  if (b[0] - a[0] > max_gap) return false;
  const double w = (t - a[0]) / (b[0] - a[0]);
  readings->resize(a.size() - 1);
  for (size_t c = 1; c < a.size(); ++c) (*readings)[c - 1] = a[c] + w * (b[c] - a[c]);
  return true;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// One examined frame.
struct Record {
  int frame = 0;
  double t = 0;     // video clock
  int window = -1;  // settled configuration
  Detection detection;
  cv::Mat crop;             // grey, around the frame's best blob, for the report
  cv::Point crop_centre;
};

constexpr int kCrop = 32;

// The overlay of an examined frame: the foreground mask in red, the
// candidates (yellow, or grey with the reason they are not a tip).
cv::Mat OverlayBase(const cv::Mat& grey, const DetectionTrace& trace) {
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  if (!trace.mask.empty()) out.setTo(cv::Scalar(0, 0, 255), trace.mask);
  for (const Candidate& c : trace.candidates) {
    const cv::Scalar colour = c.rejected ? cv::Scalar(160, 160, 160) : cv::Scalar(0, 255, 255);
    cv::rectangle(out, c.box, colour, 1);
    if (c.rejected)
      cv::putText(out, c.rejected, c.box.br() + cv::Point(2, 0), cv::FONT_HERSHEY_PLAIN, 0.8, colour);
  }
  return out;
}

// Then the tip taken (green) and a line naming frame, time, configuration and verdict.
void OverlayFinish(const std::string& camera, const Record& r, cv::Mat* out) {
  const Detection& d = r.detection;
  if (d.verdict == Verdict::kFound) {
    const cv::Scalar green(0, 255, 0);
    const cv::Point p(static_cast<int>(std::lround(d.tip.u * 16)), static_cast<int>(std::lround(d.tip.v * 16)));
    cv::circle(*out, p, 8 * 16, green, 1, cv::LINE_AA, 4);
  }
  std::ostringstream text;
  text.precision(3);
  text << std::fixed << camera << "  frame " << r.frame << "  t " << r.t << " s  configuration " << r.window << ": "
       << VerdictName(d.verdict);
  if (d.verdict == Verdict::kFound) text << "  q " << d.tip.quality;
  cv::rectangle(*out, cv::Rect(0, 0, out->cols, 18), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(*out, text.str(), cv::Point(4, 13), cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

// One camera's single pass over its stream.
class CameraWorker {
 public:
  CameraWorker(std::string camera, FrameSource* source, std::vector<Interval> segments,
               const std::vector<Interval>& windows, const Table& log, const Options& o,
               const std::string& overlay_dir, const std::atomic<bool>* stop, std::atomic<long>* frames_done)
      : camera_(std::move(camera)), source_(source), segments_(std::move(segments)), windows_(windows), log_(log),
        o_(o), overlay_dir_(overlay_dir), stop_(stop), frames_done_(frames_done) {}

  void Run() {
    Frame frame;
    while (!*stop_ && source_->Grab(&frame)) {
      ++stats.frames;
      ++*frames_done_;
      const double tl = frame.t + o_.log_offset;
      frames_outside_log += tl < log_.rows.front()[0] || tl > log_.rows.back()[0];
      while (segment_ < segments_.size() && tl > segments_[segment_].end) CloseSegment();
      if (segment_ == segments_.size() || tl < segments_[segment_].begin) continue;
      if (!open_) OpenSegment();
      while (window_ < windows_.size() && tl > windows_[window_].end) ++window_;
      const bool in_window = window_ < windows_.size() && tl >= windows_[window_].begin;
      const bool learn = !learned_ && next_target_ < targets_.size() && tl >= targets_[next_target_];
      if (!learn && !in_window) continue;
      if (!source_->Retrieve(&frame)) break;
      // `image` and `grey` reuse their buffers frame after frame, unless a
      // frame is kept waiting for its background: then it takes them along
      // and the grey buffer returns to `pool_` once the frame is examined.
      cv::Mat& image = frame.image;
      if (grey_.empty() && !pool_.empty()) grey_ = std::move(pool_.back()), pool_.pop_back();
      if (image.channels() == 1) image.copyTo(grey_);
      else cv::cvtColor(image, grey_, cv::COLOR_BGR2GRAY);
      const cv::Mat& grey = grey_;
      if (learn) {
        background_->Learn(o_.cue == Cue::kColour ? image : grey);  // the colour cue compares colours
        while (next_target_ < targets_.size() && targets_[next_target_] <= tl) ++next_target_;
        if (next_target_ == targets_.size()) EndLearning();
      }
      if (!in_window) continue;
      Pending p{Record{frame.index, frame.t, static_cast<int>(window_), {}, {}, {}},
                o_.cue == Cue::kColour ? image : grey, grey};
      if (learned_) {
        Examine(p);
      } else if (static_cast<int>(pending_.size()) < o_.max_buffered_frames) {
        pending_.push_back(std::move(p));
        // The next frame must not overwrite the ones waiting.
        if (o_.cue == Cue::kColour) image = cv::Mat();
        grey_ = cv::Mat();
      } else {
        p.record.detection.verdict = Verdict::kBufferFull;
        Keep(p.record, cv::Mat());
      }
    }
    if (!source_->Error().empty()) error = source_->Error();
    if (open_) CloseSegment();
    ResolveWindow();
  }

  std::vector<Record> records;
  std::vector<SegmentBackground> backgrounds;
  CameraStats stats;
  int frames_outside_log = 0;
  std::string error;

 private:
  struct Pending {
    Record record;
    cv::Mat image, grey;
  };
  struct Examined {
    Record record;
    cv::Mat overlay;  // mask and candidates drawn; tip and verdict follow at ResolveWindow
  };

  void OpenSegment() {
    const Interval& s = segments_[segment_];
    const double learn_end = o_.learning_time > 0 ? std::min(s.end, s.begin + o_.learning_time) : s.end;
    targets_.clear();
    for (int i = 0; i < o_.background_frames; ++i)
      targets_.push_back(s.begin + (learn_end - s.begin) * i / (o_.background_frames - 1));
    next_target_ = 0;
    background_ = MakeBackground(o_.background, o_.background_frames);
    learned_ = false;
    background_ok_ = false;
    open_ = true;
    ++stats.segments;
  }

  void EndLearning() {
    learned_ = true;
    background_ok_ = background_->Finish();
    if (!background_ok_) ++stats.segments_without_background;
    const Interval& s = segments_[segment_];
    backgrounds.push_back({camera_, static_cast<int>(segment_), s.begin, s.end, background_->Learned(),
                           background_ok_ ? background_->Image().clone() : cv::Mat()});
    for (Pending& p : pending_) {
      Examine(p);
      pool_.push_back(std::move(p.grey));  // reused by the next segment's waiting frames
    }
    pending_.clear();
  }

  void CloseSegment() {
    if (open_ && !learned_) EndLearning();
    open_ = false;
    ++segment_;
  }

  void Examine(Pending& p) {
    DetectionTrace trace;
    const bool overlay = !overlay_dir_.empty();
    if (!background_ok_) {
      p.record.detection.verdict = Verdict::kNoBackground;
    } else {
      p.record.detection = Detect(p.image, p.grey, background_->Image(), o_, overlay ? &trace : nullptr, &scratch_);
      if (p.record.detection.verdict == Verdict::kFound) {
        const Tip& t = p.record.detection.tips.front();
        p.record.crop_centre = {static_cast<int>(std::lround(t.u)), static_cast<int>(std::lround(t.v))};
        const cv::Rect box = cv::Rect(p.record.crop_centre - cv::Point(kCrop / 2, kCrop / 2), cv::Size(kCrop, kCrop)) &
                             cv::Rect(0, 0, p.grey.cols, p.grey.rows);
        p.record.crop = p.grey(box).clone();
      }
    }
    Keep(p.record, overlay ? OverlayBase(p.grey, trace) : cv::Mat());
  }

  // Frames arrive in order, so a window is complete when the next one starts.
  void Keep(const Record& r, cv::Mat overlay) {
    if (!window_records_.empty() && window_records_.front().record.window != r.window) ResolveWindow();
    window_records_.push_back({r, std::move(overlay)});
  }

  // Which tip-shaped blob is the tip: the one that stays still, found in the
  // most frames of the window (within still_radius). A second blob as still
  // and as frequent makes the window ambiguous; frames whose blobs are all
  // elsewhere saw something moving, not the tip.
  void ResolveWindow() {
    if (window_records_.empty()) return;
    struct Ref {
      size_t frame;
      const Tip* tip;
    };
    std::vector<Ref> tips;
    for (size_t k = 0; k < window_records_.size(); ++k)
      for (const Tip& t : window_records_[k].record.detection.tips) tips.push_back({k, &t});
    auto support = [&](const Tip& c) {
      std::vector<char> seen(window_records_.size(), 0);
      for (const Ref& r : tips)
        if (std::hypot(r.tip->u - c.u, r.tip->v - c.v) <= o_.still_radius) seen[r.frame] = 1;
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
      ambiguous = ambiguous || (std::hypot(tips[i].tip->u - best->u, tips[i].tip->v - best->v) > 3 * o_.still_radius &&
                                supports[i] >= std::max<long>(o_.min_detections, (best_support + 1) / 2));
    const Tip still = best ? *best : Tip();  // `best` points into the records cleared below
    for (Examined& e : window_records_) {
      Detection& d = e.record.detection;
      stats.crowded += d.tips.size() > 1;
      if (d.verdict == Verdict::kFound) {
        const Tip* nearest = nullptr;
        auto distance = [&](const Tip& t) { return std::hypot(t.u - still.u, t.v - still.v); };
        for (const Tip& t : d.tips)
          if (distance(t) <= o_.still_radius && (!nearest || distance(t) < distance(*nearest))) nearest = &t;
        if (ambiguous) d.verdict = Verdict::kAmbiguous;
        else if (!nearest) d.verdict = Verdict::kMoving;
        else d.tip = *nearest;
        // Keep the crop only if it shows the tip taken.
        if (d.verdict != Verdict::kFound || std::hypot(d.tip.u - e.record.crop_centre.x, d.tip.v - e.record.crop_centre.y) > 2)
          e.record.crop.release();
      }
      ++stats.examined;
      ++stats.verdicts[static_cast<int>(d.verdict)];
      if (!e.overlay.empty()) WriteOverlay(e);
      d.tips.clear();
      d.tips.shrink_to_fit();
      records.push_back(e.record);
    }
    window_records_.clear();
  }

  void WriteOverlay(Examined& e) {
    if (overlay_dir_.empty()) return;
    if (!writer_.isOpened()) {
      const std::string path = (std::filesystem::path(overlay_dir_) / (camera_ + "_overlay.avi")).string();
      const double fps = source_->Fps() > 0 ? source_->Fps() : 10;
      if (!writer_.open(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, e.overlay.size(), true)) {
        if (error.empty()) error = path + ": cannot write the overlay video.";
        overlay_dir_.clear();
        return;
      }
    }
    OverlayFinish(camera_, e.record, &e.overlay);
    writer_ << e.overlay;
  }

  std::string camera_;
  FrameSource* source_;
  std::vector<Interval> segments_;
  const std::vector<Interval>& windows_;
  const Table& log_;
  const Options& o_;
  std::string overlay_dir_;
  const std::atomic<bool>* stop_;
  std::atomic<long>* frames_done_;

  size_t segment_ = 0, window_ = 0;
  bool open_ = false, learned_ = false, background_ok_ = false;
  std::vector<double> targets_;
  size_t next_target_ = 0;
  std::unique_ptr<Background> background_;
  std::deque<Pending> pending_;
  std::vector<Examined> window_records_;
  cv::Mat grey_;
  std::vector<cv::Mat> pool_;  // grey buffers of frames examined, for frames to come
  DetectScratch scratch_;
  cv::VideoWriter writer_;
};

std::string Seconds(double t) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << t;
  return s.str();
}

// Why a settled window gave no sample, from its records.
std::string VerdictSummary(const std::string& camera, const std::vector<const Record*>& records) {
  std::array<int, static_cast<int>(Verdict::kNumVerdicts)> count{};
  for (const Record* r : records) ++count[static_cast<int>(r->detection.verdict)];
  std::string out = camera + " " + std::to_string(count[0]) + " of " + std::to_string(records.size()) + " frames with a tip";
  std::string why;
  for (int v = 1; v < static_cast<int>(Verdict::kNumVerdicts); ++v)
    if (count[v]) why += (why.empty() ? "" : ", ") + std::string(VerdictName(static_cast<Verdict>(v))) + " " + std::to_string(count[v]);
  return why.empty() ? out : out + " (" + why + ")";
}

// The joint log's columns: t, joint_1..joint_N, cam_right, cam_left.
std::vector<std::string> LogColumns(const model::RigLayout& layout) {
  std::vector<std::string> cols{"t"};
  for (int j = 1; j <= layout.NumJoints(); ++j) cols.push_back("joint_" + std::to_string(j));
  cols.push_back("cam_right");
  cols.push_back("cam_left");
  return cols;
}

// Settled windows: every reading still, with settle_margin dropped at both ends.
std::vector<Interval> SettledWindows(const Table& log, const model::RigLayout& layout, const Options& o) {
  std::vector<int> all;
  for (int c = 1; c <= layout.NumReadings(); ++c) all.push_back(c);
  std::vector<Interval> windows;
  for (const Interval& w : StillIntervals(log, all, o.settle_tolerance, o.settle_time, o.max_log_gap))
    if (w.end - w.begin > 2 * o.settle_margin) windows.push_back({w.begin + o.settle_margin, w.end - o.settle_margin});
  return windows;
}

}  // namespace

std::string FormatStats(const Stats& st) {
  std::ostringstream out;
  for (const auto* c : {&st.left, &st.right}) {
    out << (c == &st.left ? "left: " : "right: ") << c->frames << " frames read, " << c->examined
        << " examined in settled windows: " << c->verdicts[0] << " with the tip";
    for (int v = 1; v < static_cast<int>(Verdict::kNumVerdicts); ++v)
      if (c->verdicts[v]) out << ", " << c->verdicts[v] << " " << VerdictName(static_cast<Verdict>(v));
    if (c->crowded) out << "; " << c->crowded << " with more than one tip-shaped blob";
    out << "; " << c->segments << " still segments";
    if (c->segments_without_background) out << " (" << c->segments_without_background << " without a background)";
    out << "\n";
  }
  out << "pairs: " << st.pairs << " left frames paired with a right frame, " << st.unpaired << " unpaired";
  if (st.log_gaps) out << ", " << st.log_gaps << " at a gap in the joint log";
  if (st.frames_outside_log) out << "; " << st.frames_outside_log << " frames outside the joint log's time span";
  out << "\n";
  for (const std::string& d : st.dropped) out << "  dropped " << d << "\n";
  out << st.settled << " settled configurations in the joint log, " << st.dropped.size() << " dropped";
  if (st.stopped) out << "; stopped before the end";
  out << "\n";
  return out.str();
}

bool SettledConfigurations(const std::string& joint_log, const model::RigLayout& layout, const Options& o,
                           std::vector<Eigen::VectorXd>* configurations, std::string* error) {
  configurations->clear();
  if (!o.IsValid(error)) return false;
  Table log;
  if (!ReadTable(joint_log, LogColumns(layout), &log, error)) return false;
  for (const Interval& w : SettledWindows(log, layout, o)) {
    std::vector<std::vector<double>> columns(layout.NumReadings());
    for (const auto& row : log.rows)
      if (row[0] >= w.begin && row[0] <= w.end)
        for (size_t c = 0; c < columns.size(); ++c) columns[c].push_back(row[c + 1]);
    if (columns.front().empty()) continue;
    Eigen::VectorXd q(layout.NumReadings());
    for (size_t c = 0; c < columns.size(); ++c) q[c] = Median(columns[c]);
    configurations->push_back(q);
  }
  return true;
}

bool Track(const RecordingFiles& files, const model::RigLayout& layout, const Options& o, TrackResult* result,
           std::string* error, const TrackHooks& hooks) {
  *result = TrackResult();
  if (!o.IsValid(error)) return false;
  if (layout.left.dimensions != 2 || layout.right.dimensions != 2) {
    *error = "the tracker needs two-dimensional cameras";
    return false;
  }
  const int n = layout.NumJoints();
  Table log;
  if (!ReadTable(files.joint_log, LogColumns(layout), &log, error)) return false;
  std::unique_ptr<FrameSource> left_source = OpenSource(files.left_video, files.left_timestamps, error);
  if (!left_source) return false;
  std::unique_ptr<FrameSource> right_source = OpenSource(files.right_video, files.right_timestamps, error);
  if (!right_source) return false;

  // Where the frame times are known in advance: the two streams must overlap,
  // and the log must cover some of that time.
  double l0, l1, r0, r1;
  if (left_source->TimeSpan(&l0, &l1) && right_source->TimeSpan(&r0, &r1)) {
    if (std::max(l0, r0) >= std::min(l1, r1)) {
      *error = files.left_timestamps + " and " + files.right_timestamps + ": the two videos do not overlap in time (" +
               Seconds(l0) + "–" + Seconds(l1) + " s and " + Seconds(r0) + "–" + Seconds(r1) +
               " s); were they recorded together?";
      return false;
    }
    const double g0 = log.rows.front()[0] - o.log_offset, g1 = log.rows.back()[0] - o.log_offset;
    if (g0 >= std::min(l1, r1) || g1 <= std::max(l0, r0)) {
      *error = files.joint_log + ": the joint log (" + Seconds(log.rows.front()[0]) + "–" + Seconds(log.rows.back()[0]) +
               " s) does not cover the videos (" + Seconds(std::max(l0, r0)) + "–" + Seconds(std::min(l1, r1)) +
               " s); check that both use the same clock (data.recording.log_offset).";
      return false;
    }
  }
  if (!hooks.overlay_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(hooks.overlay_dir, ec);
    if (ec) {
      *error = hooks.overlay_dir + ": cannot create the overlay folder (" + ec.message() + ").";
      return false;
    }
  }

  // Log columns: 0 t, 1..n joints, n+1 cam_right, n+2 cam_left.
  const std::vector<Interval> windows = SettledWindows(log, layout, o);
  const double min_segment = std::min(0.2, o.settle_time);
  std::vector<Interval> still_right = StillIntervals(log, {n + 1}, o.settle_tolerance, min_segment, o.max_log_gap);
  std::vector<Interval> still_left = StillIntervals(log, {n + 2}, o.settle_tolerance, min_segment, o.max_log_gap);
  Stats& stats = result->stats;
  stats.settled = static_cast<int>(windows.size());

  std::atomic<bool> stop{false};
  std::atomic<long> done{0};
  const long total = left_source->Count() >= 0 && right_source->Count() >= 0
                         ? static_cast<long>(left_source->Count()) + right_source->Count() : -1;
  // The first report comes before any frame: a stop asked for at once is
  // honoured however quickly the recording would track.
  if (hooks.progress && !hooks.progress({0, total})) stop = true, stats.stopped = true;
  CameraWorker left("left", left_source.get(), still_left, windows, log, o, hooks.overlay_dir, &stop, &done);
  CameraWorker right("right", right_source.get(), still_right, windows, log, o, hooks.overlay_dir, &stop, &done);
  std::atomic<int> running{2};
  std::thread tl([&] { left.Run(); --running; });
  std::thread tr([&] { right.Run(); --running; });
  while (running > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (hooks.progress && !stop && !hooks.progress({done.load(), total})) {
      stop = true;
      stats.stopped = true;
    }
  }
  tl.join();
  tr.join();
  if (hooks.progress) hooks.progress({done.load(), total});
  for (const CameraWorker* c : {&left, &right})
    if (!c->error.empty()) {
      *error = c->error;
      return false;
    }
  stats.left = left.stats;
  stats.right = right.stats;
  stats.frames_outside_log = left.frames_outside_log + right.frames_outside_log;
  result->backgrounds = left.backgrounds;
  result->backgrounds.insert(result->backgrounds.end(), right.backgrounds.begin(), right.backgrounds.end());

  // Pairing: each examined left frame with the nearest examined right frame
  // of the same window within pair_tolerance (records are in time order).
  std::map<int, std::vector<const Record*>> left_of, right_of;
  for (const Record& r : left.records) left_of[r.window].push_back(&r);
  for (const Record& r : right.records) right_of[r.window].push_back(&r);
  struct Pair {
    const Record *l, *r;
    std::vector<double> readings;
  };
  std::map<int, std::vector<Pair>> pairs_of;
  for (auto& [w, lefts] : left_of) {
    const std::vector<const Record*>& rights = right_of[w];
    size_t k = 0;
    for (const Record* l : lefts) {
      while (k + 1 < rights.size() && std::abs(rights[k + 1]->t - l->t) <= std::abs(rights[k]->t - l->t)) ++k;
      if (k >= rights.size() || std::abs(rights[k]->t - l->t) > o.pair_tolerance) {
        ++stats.unpaired;
        continue;
      }
      ++stats.pairs;
      const Record* r = rights[k];
      if (l->detection.verdict != Verdict::kFound || r->detection.verdict != Verdict::kFound) continue;
      Pair p{l, r, {}};
      if (!Interpolate(log, 0.5 * (l->t + r->t) + o.log_offset, o.max_log_gap, &p.readings)) {
        ++stats.log_gaps;
        continue;
      }
      pairs_of[w].push_back(std::move(p));
    }
  }

  // One sample per settled window: the medians of its pairs.
  for (int w = 0; w < static_cast<int>(windows.size()); ++w) {
    const std::vector<Pair>& pairs = pairs_of[w];
    const std::string where = "configuration " + std::to_string(w) + " (log " + Seconds(windows[w].begin) + "–" +
                              Seconds(windows[w].end) + " s)";
    if (left_of[w].empty() && right_of[w].empty()) {
      if (!stats.stopped) stats.dropped.push_back(where + ": no frame of either video falls in it");
      continue;
    }
    auto found = [](const std::vector<const Record*>& records) {
      return std::count_if(records.begin(), records.end(),
                           [](const Record* r) { return r->detection.verdict == Verdict::kFound; });
    };
    const double found_left = static_cast<double>(found(left_of[w])) / std::max<size_t>(1, left_of[w].size());
    const double found_right = static_cast<double>(found(right_of[w])) / std::max<size_t>(1, right_of[w].size());
    if (std::min(found_left, found_right) < o.min_found_fraction) {
      auto blank = [](const std::vector<const Record*>& records) {
        return !records.empty() && std::all_of(records.begin(), records.end(), [](const Record* r) {
          return r->detection.verdict == Verdict::kNoForeground;
        });
      };
      const std::string why =
          blank(left_of[w]) || blank(right_of[w])
              ? "no frame shows anything tip-like against the background: the tip is hidden, or, if the arm "
                "stood still for as long as the camera did, the background holds the tip (keep the head still "
                "while the arm visits several configurations)"
              : "the tip is found in too few of its frames (min_found_fraction " + Seconds(o.min_found_fraction) +
                    "), so it is likely partly hidden";
      stats.dropped.push_back(where + ": " + why + "; " + VerdictSummary("left", left_of[w]) + ", " +
                              VerdictSummary("right", right_of[w]));
      continue;
    }
    if (static_cast<int>(pairs.size()) < o.min_detections) {
      stats.dropped.push_back(where + ": " + std::to_string(pairs.size()) + " frame pairs with the tip in both images, " +
                              std::to_string(o.min_detections) + " needed; " + VerdictSummary("left", left_of[w]) +
                              ", " + VerdictSummary("right", right_of[w]));
      continue;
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
    for (const Pair& p : pairs)
      if (!p.l->crop.empty() && !p.r->crop.empty()) {
        s.thumb_left = p.l->crop, s.thumb_right = p.r->crop;
        break;
      }
    if (std::max(s.spread_left, s.spread_right) > o.max_spread) {
      stats.dropped.push_back(where + ": its detections disagree (spread " + Seconds(s.spread_left) + " px left, " +
                              Seconds(s.spread_right) + " px right; max_spread " + Seconds(o.max_spread) +
                              "): the tip moved, or something else was taken for it");
      continue;
    }
    result->samples.push_back(s);
  }
  return true;
}

}  // namespace autocal::tracker
