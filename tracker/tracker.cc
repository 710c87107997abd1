#include "tracker/tracker.h"

#include "base/numbers.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

#include "tracker/bag_source.h"
#include "tracker/source.h"
#include "tracker/stream.h"
#include "tracker/table.h"

namespace autocal::tracker {
namespace {

// The joint log's columns: t, then the readings.
std::vector<std::string> LogColumns(const model::RigLayout& layout) {
  std::vector<std::string> cols{"t"};
  for (std::string& name : layout.ReadingNames()) cols.push_back(std::move(name));
  return cols;
}

// The recording's joint log: its CSV, or its bag's joint states.
bool ReadLog(const RecordingFiles& files, const model::RigLayout& layout, Table* log, std::string* error,
             std::string* damage = nullptr) {
  if (files.FromBag()) return ReadBagLog(files.bag, LogColumns(layout), layout, log, error, damage);
  return ReadTable(files.joint_log, LogColumns(layout), log, error);
}

// One camera's frames: its video (or image folder, or stream), or its bag topic.
std::unique_ptr<FrameSource> OpenCamera(const RecordingFiles& files, bool left, Pixels pixels, std::string* error) {
  if (files.FromBag()) return OpenBagSource(files.bag, left ? files.bag.left_image : files.bag.right_image, error, pixels);
  return OpenSource(left ? files.left_video : files.right_video, left ? files.left_timestamps : files.right_timestamps,
                    error, pixels);
}

}  // namespace

RecordingFiles RecordingFiles::InFolder(const std::string& folder) {
  auto in = [&](const char* name) {
    return folder.empty() ? std::string(name) : (std::filesystem::path(folder) / name).string();
  };
  RecordingFiles f;
  f.left_video = in("left.avi"), f.right_video = in("right.avi");
  f.left_timestamps = in("left_frames.csv"), f.right_timestamps = in("right_frames.csv");
  f.joint_log = in("joints.csv");
  return f;
}

std::string RecordingFiles::LogName() const {
  if (!FromBag()) return joint_log;
  std::string out;
  for (const std::string& f : bag.files) out += (out.empty() ? "" : ", ") + f;
  return out + " " + bag.joint_states;
}

std::string LogSpan(double begin, double end, double log_start) {
  if (std::isfinite(log_start) && std::abs(log_start) >= 1e6)
    return FormatFixed(begin - log_start) + "–" + FormatFixed(end - log_start) + " s into the joint log";
  return FormatFixed(begin) + "–" + FormatFixed(end) + " s";
}

// Above this σ (px) a soft lens shifts the tips along the pointer by more
// than the fit can tell from noise. Measured on the default recording
// rendered through each world (bench/harsh_world.sh): the lab's 0.53 px left
// the tips 0.003 px off along the pointer and every parameter within 3 std;
// the factory's 0.82 px 0.012–0.016 px, and the pointer's length 5 std off.
constexpr double kSoftLensBlur = 0.7;

bool SoftLens(double blur_left, double blur_right) {
  return blur_left > kSoftLensBlur || blur_right > kSoftLensBlur;
}

std::string SoftLensNote(double blur_left, double blur_right, bool shift_fitted) {
  const bool left = blur_left > kSoftLensBlur, right = blur_right > kSoftLensBlur;
  if (!left && !right) return "";
  const std::string which =
      left && right ? "both cameras' lenses are soft (their tips show a point-spread of σ " +
                          FormatNumber(blur_left, 2) + " and " + FormatNumber(blur_right, 2) + " px)"
                    : std::string("the ") + (left ? "left" : "right") +
                          " camera's lens is soft (its tips show a point-spread of σ " +
                          FormatNumber(left ? blur_left : blur_right, 2) + " px)";
  const std::string shift =
      "a lens this soft in a compressed, noisy image leaves the tips off along the pointer, the same way at every "
      "configuration (0.012–0.023 px on rendered recordings)";
  if (shift_fitted)
    return which + ": " + shift + ", so each camera's shift is fitted (left.tip_shift, right.tip_shift). On " +
           "rendered recordings that brought every parameter within 3.4 std of the truth, where without it the " +
           "pointer's length was 5–8 std off; the pointer's length still kept a bias of some 2.8 std on average " +
           "(docs/ACCURACY.md, \"A harsh world\"). Focus the lens, or give the pointer's length a prior from its " +
           "drawing; solver.tip_shift: false leaves the shift out.";
  return which + ": " + shift + ", and without solver.tip_shift the fit absorbs it into the pointer's length and " +
         "the cameras' depths, which came out 5–8 std off, beyond what their std hold (docs/ACCURACY.md, " +
         "\"A harsh world\"). Fit the shift (solver.tip_shift: true), focus the lens, or give the pointer's " +
         "length a prior from its drawing.";
}

std::string FormatStats(const Stats& st) {
  std::ostringstream out;
  for (const std::string& d : st.damage) out << "damaged: " << d << "\n";
  for (const auto* c : {&st.left, &st.right}) {
    out << (c == &st.left ? "left: " : "right: ") << c->frames << " frames read, " << c->examined
        << " examined in settled windows: " << c->verdicts[0] << " with the tip";
    for (int v = 1; v < static_cast<int>(Verdict::kNumVerdicts); ++v)
      if (c->verdicts[v]) out << ", " << c->verdicts[v] << " " << VerdictName(static_cast<Verdict>(v));
    if (c->crowded) out << "; " << c->crowded << " with more than one tip-shaped blob";
    out << "; " << c->segments << " still segments";
    if (c->segments_without_background) out << " (" << c->segments_without_background << " without a background)";
    if (c->segments_learned_early)
      out << " (" << c->segments_learned_early << " learned from its start only: its settled frames would overflow "
          << "max_buffered_frames while they waited for the whole)";
    if (c->lens.blur >= 0)
      out << "; the lens's blur at the tips σ " << FormatNumber(c->lens.blur, 2) << " px ("
          << (c->lens.blur > kSoftLensBlur    ? "soft: the tip is fitted through it; a run on the recording fits its "
                                                  "shift along the pointer, solver.tip_shift"
              : c->lens.blur > kSharpLensBlur ? "soft: the tip is fitted through it"
                                              : "sharp")
          << ")";
    if (c->lens.vignetting > 0)
      out << "; its light falls off to " << FormatNumber(100 * (1 - c->lens.vignetting), 2)
          << " % at the corners (the bright threshold follows it)";
    out << "\n";
  }
  out << "pairs: " << st.pairs << " left frames paired with a right frame, " << st.unpaired << " unpaired";
  if (st.log_gaps) out << ", " << st.log_gaps << " at a gap in the joint log";
  if (st.frames_outside_log) out << "; " << st.frames_outside_log << " frames outside the joint log's time span";
  out << "\n";
  bool hidden = false;
  for (const DroppedConfiguration& d : st.dropped) {
    out << "  dropped configuration " << d.configuration << " (" << LogSpan(d.t_begin, d.t_end, st.log_start)
        << "): " << d.brief << "\n";
    hidden = hidden || d.brief.rfind("hidden", 0) == 0;
  }
  if (hidden)
    out << "  (hidden: no frame shows anything tip-like against the background. The tip is hidden, or, if the arm "
           "stood still for as long as the camera did, the background holds the tip: keep the head still while the "
           "arm visits several configurations.)\n";
  out << st.settled << " settled configurations in the joint log, " << st.dropped.size() << " dropped";
  if (st.stopped) out << "; stopped before the end";
  out << "\n";
  const Stats::Motion& m = st.motion;
  if (m.grab_timed)
    out << "moving arm: " << m.grab_timed << " frames not used: the camera does not stamp its frames with their "
        << "exposure time, and the host's time at grab is too late and too uneven to place a moving tip\n";
  if (m.frames || m.buffer_full) {
    out << "moving arm: " << m.samples << " samples from " << m.frames << " frames held (both cameras): " << m.found
        << " followed to the tip";
    if (m.detected) out << " (" << m.detected << " of them slow, placed as a settled tip is)";
    if (m.lost) out << ", " << m.lost << " lost";
    if (m.blurred) out << ", " << m.blurred << " too blurred (max_speed_px)";
    if (m.touched) out << ", " << m.touched << " in front of something moving (max_touched)";
    if (m.disagree) out << ", " << m.disagree << " where the two passes disagree";
    if (m.unfitted) out << ", " << m.unfitted << " the still tip's template did not fit";
    if (m.unanchored) out << ", " << m.unanchored << " in moves without a tip at both ends";
    if (m.buffer_full) out << "; " << m.buffer_full << " dropped, the buffer full (max_buffered_frames)";
    if (m.unpaired) out << "; " << m.unpaired << " left frames without the right tip around their time";
    if (m.at_still)
      out << "; " << m.at_still << " left frames not made samples: both tips still at their settled tip (still_radius)";
    out << "\n";
  }
  return out.str();
}

bool ReadJointLog(const RecordingFiles& files, const model::RigLayout& layout, model::JointTrajectory* log,
                  std::string* error) {
  Table table;
  if (!ReadLog(files, layout, &table, error)) return false;
  if (table.rows.size() < 2) {
    *error = files.LogName() + ": the joint log needs at least two rows to interpolate between.";
    return false;
  }
  std::vector<double> times;
  std::vector<Eigen::VectorXd> rows;
  for (const auto& row : table.rows) {
    times.push_back(row[0]);
    rows.push_back(Eigen::Map<const Eigen::VectorXd>(row.data() + 1, static_cast<Eigen::Index>(row.size()) - 1));
  }
  *log = model::JointTrajectory(std::move(times), std::move(rows));
  return true;
}

bool SettledConfigurations(const RecordingFiles& files, const model::RigLayout& layout, const Options& o,
                           std::vector<Eigen::VectorXd>* configurations, std::string* error) {
  configurations->clear();
  if (!o.IsValid(error)) return false;
  Table log;
  if (!ReadLog(files, layout, &log, error)) return false;
  for (const auto& [begin, end] : SettledWindows(log.rows, layout, o)) {
    std::vector<std::vector<double>> columns(layout.NumReadings());
    for (const auto& row : log.rows)
      if (row[0] >= begin && row[0] <= end)
        for (size_t c = 0; c < columns.size(); ++c) columns[c].push_back(row[c + 1]);
    if (columns.front().empty()) continue;
    Eigen::VectorXd q(layout.NumReadings());
    for (size_t c = 0; c < columns.size(); ++c) q[c] = Median(columns[c]);
    configurations->push_back(q);
  }
  return true;
}

namespace {

// Where the frame times are known in advance: the two streams must overlap,
// and the log must cover some of that time.
bool CheckSpans(const RecordingFiles& files, FrameSource& left, FrameSource& right, const Table& log,
                double log_offset, std::string* error) {
  double l0, l1, r0, r1;
  if (!left.TimeSpan(&l0, &l1) || !right.TimeSpan(&r0, &r1)) return true;
  if (std::max(l0, r0) >= std::min(l1, r1)) {
    *error = files.left_timestamps + " and " + files.right_timestamps + ": the two videos do not overlap in time (" +
             FormatFixed(l0) + "–" + FormatFixed(l1) + " s and " + FormatFixed(r0) + "–" + FormatFixed(r1) +
             " s); were they recorded together?";
    return false;
  }
  const double g0 = log.rows.front()[0] - log_offset, g1 = log.rows.back()[0] - log_offset;
  if (g0 >= std::min(l1, r1) || g1 <= std::max(l0, r0)) {
    *error = files.LogName() + ": the joint log (" + FormatFixed(log.rows.front()[0]) + "–" +
             FormatFixed(log.rows.back()[0]) + " s) does not cover the videos (" + FormatFixed(std::max(l0, r0)) +
             "–" + FormatFixed(std::min(l1, r1)) + " s); check that both use the same clock (data.recording.log_offset).";
    return false;
  }
  return true;
}

// Each video fed to the tracker on its own thread, decoding only the frames
// it wants, with progress; true when the user asked to stop.
bool FeedFrames(FrameSource& left_source, FrameSource& right_source, StreamTracker& stream, const TrackHooks& hooks) {
  std::atomic<bool> stop{false};
  std::atomic<long> done{0};
  const long total = left_source.Count() >= 0 && right_source.Count() >= 0
                         ? static_cast<long>(left_source.Count()) + right_source.Count() : -1;
  // The first report comes before any frame: a stop asked for at once is
  // honoured however quickly the recording would track.
  bool stopped = hooks.progress && !hooks.progress({0, total});
  if (stopped) stop = true;
  auto feed = [&](FrameSource* source, Camera camera) {
    Frame frame;
    while (!stop) {
      if (!source->Grab(&frame)) {
        if (source->Error().empty()) stream.EndOfFrames(camera);  // the video's end
        return;
      }
      ++done;
      // A frame not wanted keeps the previous frame's pixels: the tracker
      // does not look at them.
      frame.jpeg.clear();
      switch (stream.Wants(camera, frame.t)) {
        case StreamTracker::Need::kNothing: break;
        case StreamTracker::Need::kJpeg:
          if (source->RetrieveJpeg(&frame)) break;
          [[fallthrough]];
        case StreamTracker::Need::kPixels:
          if (!source->Retrieve(&frame)) return;
      }
      stream.PushFrame(camera, frame);
    }
  };
  // Progress every 100 ms, and the end as soon as both threads are done.
  std::mutex mutex;
  std::condition_variable finished;
  int running = 2;
  auto feed_then_say = [&](FrameSource* source, Camera camera) {
    feed(source, camera);
    const std::lock_guard<std::mutex> lock(mutex);
    if (--running == 0) finished.notify_one();
  };
  std::thread tl(feed_then_say, &left_source, Camera::kLeft);
  std::thread tr(feed_then_say, &right_source, Camera::kRight);
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex);
    if (finished.wait_for(lock, std::chrono::milliseconds(100), [&] { return running == 0; })) break;
    lock.unlock();
    if (hooks.progress && !stop && !hooks.progress({done.load(), total})) stop = true, stopped = true;
  }
  tl.join();
  tr.join();
  if (hooks.progress) hooks.progress({done.load(), total});
  return stopped;
}

}  // namespace

bool Track(const RecordingFiles& files, const model::Rig& rig, const Options& o, TrackResult* result,
           std::string* error, const TrackHooks& hooks) {
  *result = TrackResult();
  if (!o.IsValid(error)) return false;
  const model::RigLayout& layout = rig.layout;
  if (layout.left.dimensions != 2 || layout.right.dimensions != 2) {
    *error = "the tracker needs two-dimensional cameras";
    return false;
  }
  Table log;
  std::string log_damage;
  // Only the colour cue looks at colours; the others take grey frames, which
  // a video file gives without a conversion.
  const Pixels pixels = o.cue == Cue::kColour ? Pixels::kColour : Pixels::kGrey;
  // The cameras are opened while the log is read, on the core that would
  // sit idle: a bag's reader opens its file and finds its topic's messages
  // (tens of milliseconds for a ROS 1 bag or a .db3).
  std::string left_error, right_error;
  std::unique_ptr<FrameSource> left_source, right_source;
  std::thread opener([&] {
    left_source = OpenCamera(files, true, pixels, &left_error);
    if (left_source) right_source = OpenCamera(files, false, pixels, &right_error);
  });
  const bool log_read = ReadLog(files, layout, &log, error, &log_damage);
  opener.join();
  if (!log_read) return false;
  if (!left_source || !right_source) {
    *error = left_source ? right_error : left_error;
    return false;
  }

  if (!CheckSpans(files, *left_source, *right_source, log, o.log_offset, error)) return false;
  if (!hooks.overlay_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(hooks.overlay_dir, ec);
    if (ec) {
      *error = hooks.overlay_dir + ": cannot create the overlay folder (" + ec.message() + ").";
      return false;
    }
  }

  // The online tracker, fed from files: the whole log first (so every frame
  // is decided as it comes), then each video in its own thread, decoding only
  // the frames the tracker wants.
  StreamTracker stream(rig, o, hooks.overlay_dir);
  stream.StartFrom(Camera::kLeft, hooks.start_left);
  stream.StartFrom(Camera::kRight, hooks.start_right);
  for (const auto& row : log.rows)
    if (!stream.PushReadings(row[0], std::vector<double>(row.begin() + 1, row.end()), error)) {
      *error = files.LogName() + ": " + *error;
      return false;
    }
  stream.EndOfReadings();
  stream.SetFps(Camera::kLeft, left_source->Fps());
  stream.SetFps(Camera::kRight, right_source->Fps());

  const bool stopped = FeedFrames(*left_source, *right_source, stream, hooks);
  for (const FrameSource* s : {left_source.get(), right_source.get()})
    if (!s->Error().empty()) {
      *error = s->Error();
      return false;
    }
  if (stopped) stream.Stop();
  stream.Finish();
  if (!stream.Error().empty()) {
    *error = stream.Error();
    return false;
  }
  result->samples = stream.TakeSamples();
  result->stats = stream.GetStats();
  for (const std::string& d : {log_damage, left_source->Damage(), right_source->Damage()})
    if (!d.empty()) result->stats.damage.push_back(d);
  result->backgrounds = stream.Backgrounds();
  return true;
}

}  // namespace autocal::tracker
