// One camera's side of the stream tracker: its frames held until the log
// decides them, its still segments' backgrounds, the examined frames of each
// settled window resolved to one still tip, and the moves between windows
// followed from tip to tip (tracker.motion).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "base/numbers.h"
#include "tracker/stream_parts.h"

namespace autocal::tracker::stream {

namespace {

constexpr double kStillCrop = 0.1;  // px from the still tips' median: the frames whose crops make the moves' template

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

struct CameraState::HeldRows final : FrameRows {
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

void CameraState::Drain() {
  while (!incoming.empty() && Decided(incoming.front())) incoming.pop_front();
}

bool CameraState::Decided(Frame& f) {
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

void CameraState::Process(Frame& frame, double tl, const Place& seg, const Place& win) {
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
  if (!learned && targets.empty() && static_cast<int>(pending.size()) >= o.max_buffered_frames) {
    // The segment's end not known (live): learned from its frames so far, evenly thinned, not dropped.
    EndLearning();
    ++stats.segments_learned_early;
  }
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

CameraState::MoveFrame* CameraState::KeepMoving(const Frame& frame, double tl) {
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

void CameraState::FollowMoves(int w) {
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
                     {a.tip, a.t_first, a.grey, a.patch, a.origin}, o, lens ? &*lens : nullptr);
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

bool CameraState::Decode(MoveFrame& f, int from, int to) {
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

void CameraState::Release(MoveFrame& f) {
  if (!f.grey.empty()) pool.push_back(std::move(f.grey));
  if (f.jpeg.capacity()) jpeg_pool.push_back(std::move(f.jpeg));
}

bool CameraState::WantsToLearn(double tl) const {
  if (learned) return false;
  if (!targets.empty()) return next_target < targets.size() && tl >= targets[next_target];
  return tl >= reservoir_next;
}

void CameraState::OpenSegment(const Place& seg) {
  segment = seg.index;
  segment_interval = seg.interval;
  open = true, learned = false, background_ok = false;
  targets.clear(), next_target = 0;
  reservoir.clear();
  const Interval& s = seg.interval;
  const bool whole = !(o.learning_time > 0);
  if (!whole || std::isfinite(s.end)) {
    double learn_end = whole ? s.end : std::min(s.end, s.begin + o.learning_time);
    if (whole) {
      const double fits = LearnEndThatFits(s, learn_end);
      if (fits < learn_end) learn_end = fits, ++stats.segments_learned_early;
    }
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

double CameraState::LearnEndThatFits(const Interval& s, double learn_end) const {
  if (!(fps > 0)) return learn_end;
  std::vector<Interval> windows;
  {
    std::lock_guard<std::mutex> lock(tracker.log_mutex);
    windows = tracker.Windows();
  }
  const double room = 0.9 * o.max_buffered_frames / fps;  // s of settled frames the buffer holds
  double held = 0;
  for (const Interval& w : windows) {
    const double a = std::max(w.begin, s.begin), b = std::min(w.end, learn_end);
    if (b <= a) continue;
    if (held + (b - a) > room) return a + (room - held);
    held += b - a;
  }
  return learn_end;
}

void CameraState::Learn(double tl, const cv::Mat& image) {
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

void CameraState::EndLearning() {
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

void CameraState::CloseSegment() {
  if (open && !learned) EndLearning();
  open = false;
}

void CameraState::Examine(Pending& p) {
  DetectionTrace trace;
  const bool overlay = !overlay_dir.empty();
  if (!background_ok) {
    p.record.detection.verdict = Verdict::kNoBackground;
  } else {
    // Compared with the background as the frame is lit (a flicker, an
    // exposure step), not as it was learned.
    p.record.detection =
        detector->Detect(p.image, p.grey, LitBackground(p.grey, background->Image(), &lit), overlay ? &trace : nullptr);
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

void CameraState::Keep(const Record& r, cv::Mat overlay) {
  if (!window_records.empty() && window_of_records != r.window) ResolveWindow();
  window_of_records = r.window;
  window_records.push_back({r, std::move(overlay)});
}

const Tip* CameraState::ChooseStill(bool* ambiguous, long* support_of_best) const {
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
  *ambiguous = false;
  for (size_t i = 0; i < tips.size() && best; ++i)
    *ambiguous = *ambiguous || (std::hypot(tips[i].tip->u - best->u, tips[i].tip->v - best->v) > 3 * o.still_radius &&
                                supports[i] >= std::max<long>(o.min_detections, (best_support + 1) / 2));
  *support_of_best = best_support;
  return best;
}

void CameraState::KeepStill(const Tip& still) {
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

void CameraState::ResolveWindow() {
  if (window_records.empty()) {
    window_of_records = -1;
    return;
  }
  bool ambiguous = false;
  long best_support = 0;
  const Tip* best = ChooseStill(&ambiguous, &best_support);
  const Tip still = best ? *best : Tip();  // `best` points into the records cleared below
  if (o.motion.enabled && best && !ambiguous && best_support >= o.min_detections) KeepStill(still);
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
    stats.lens = detector->Shown();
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

void CameraState::AdvanceResolved(const Place& win) {
  int through;
  {
    std::lock_guard<std::mutex> lock(tracker.log_mutex);
    through = win.where == Where::kIn ? win.index : CountBefore(last_tl);
  }
  if (!pending.empty()) through = std::min(through, pending.front().record.window);
  if (window_of_records >= 0) through = std::min(through, window_of_records);
  tracker.AdvanceResolved(cam, through);
}

int CameraState::CountBefore(double tl) const {
  const std::vector<Interval> windows = tracker.Windows();
  return static_cast<int>(
      std::count_if(windows.begin(), windows.end(), [tl](const Interval& w) { return w.end < tl; }));
}

void CameraState::Finish() {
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

void CameraState::WriteOverlay(Examined& e) {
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

}  // namespace autocal::tracker::stream
