// The tracker in its online form: joint readings and each camera's frames are
// pushed in as they arrive, and a sample comes out when a settled window has
// closed and both cameras have resolved it. `Track` (tracker.h) is the driver
// that feeds it from files; the live loop feeds it from a robot and two
// cameras. One code path for recorded and live data.
//
// Per camera, frames are held until the joint log decides them: whether the
// camera was still at the frame's time (a segment, which has its own learned
// background) and whether every reading was still (a settled window, whose
// frames are examined for the tip). Settling needs the log a little beyond
// the frame (settle_margin, and 25 ms for the stillness test), so a live
// frame waits for the robot's next states. A segment's background is learned
// from frames spread over its learning phase — its first learning_time
// seconds, or with learning_time 0 the whole segment, from an evenly thinned
// reservoir of its frames — while the frames to examine wait in a bounded
// buffer. docs/TRACKER.md.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "model/rig.h"
#include "tracker/options.h"
#include "tracker/source.h"
#include "tracker/tracker.h"

namespace autocal::tracker {

enum class Camera { kLeft = 0, kRight = 1 };

class StreamTracker {
 public:
  // The nominal `rig`: its layout, and the cameras' lenses (LensOf).
  // `overlay_dir`, when not empty, receives left_overlay.avi and
  // right_overlay.avi.
  StreamTracker(const model::Rig& rig, const Options& options, const std::string& overlay_dir = "");
  ~StreamTracker();
  StreamTracker(const StreamTracker&) = delete;
  StreamTracker& operator=(const StreamTracker&) = delete;

  // Joint readings at time t (log clock): joint_1..joint_N, cam_right,
  // cam_left. Times must increase; false with `error` otherwise. A longer
  // pause than max_log_gap between two rows is a gap: no window spans it.
  bool PushReadings(double t, const std::vector<double>& readings, std::string* error);
  // Starts a camera's detector from what an earlier pass showed of its lens
  // (TipDetector::StartFrom); before its first frame.
  void StartFrom(Camera camera, const LensShown& shown);
  // No more readings will come (a recorded log, read whole): every frame can
  // be decided at once, and the last run ends with the log.
  void EndOfReadings();
  // What of a frame at video time t the tracker will look at, so a file
  // driver can skip decoding the others: kNothing; kPixels (it is learned or
  // examined; and frames the log cannot decide yet); kJpeg, a frame of the
  // moving arm held until its move can be followed (tracker.motion), for
  // which the compressed image will do (FrameSource::RetrieveJpeg), else the
  // pixels.
  enum class Need { kNothing, kPixels, kJpeg };
  Need Wants(Camera camera, double t) const;
  // The next frame of one camera, in its stream's order: frame.image (and
  // frame.jpeg) may be empty when Wants said no. Processed at once when the
  // log decides it (its image buffer, or its JPEG, is then taken, and left
  // empty or holding a spare buffer of the tracker's to decode the next frame
  // into), else kept until the log catches up. Wants
  // and PushFrame of one camera come from one thread; the two cameras'
  // threads and the readings' thread may run at once.
  void PushFrame(Camera camera, Frame& frame);
  // The camera's nominal frame rate, for the overlay video.
  void SetFps(Camera camera, double fps);
  // Tracking was stopped early (Ctrl-C): Finish does not report windows
  // without frames as dropped.
  void Stop();
  // The camera's stream has ended (not stopped), on that camera's thread:
  // once the readings have ended too, its open segment and window are closed
  // and resolved here, so that each camera's last segment (all of whose
  // frames wait for its background when learning_time is 0) is done on its
  // own thread rather than by Finish on one. False, doing nothing, while
  // readings may still come.
  bool EndOfFrames(Camera camera);
  // The streams have ended (or stopped): every open segment and window is
  // closed and resolved.
  void Finish();

  // Samples resolved since the last call, in window order.
  std::vector<TrackedSample> TakeSamples();
  // Counts so far (final after Finish).
  Stats GetStats() const;
  std::vector<SegmentBackground> Backgrounds() const;
  // The overlay's first error, if writing it failed.
  std::string Error() const;
  // The log time of the last reading pushed (−∞ before the first).
  double LogEnd() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The settled windows of a complete joint log (rows of t, readings…) as the
// tracker finds them: every reading still for settle_time, settle_margin
// dropped at both ends; [begin, end] on the log clock.
std::vector<std::pair<double, double>> SettledWindows(const std::vector<std::vector<double>>& rows,
                                                      const model::RigLayout& layout, const Options& options);

}  // namespace autocal::tracker
