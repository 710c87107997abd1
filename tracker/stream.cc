#include "tracker/stream.h"

#include <cmath>
#include <limits>

#include "base/numbers.h"
#include "tracker/stream_parts.h"

namespace autocal::tracker {

using stream::CameraState;
using stream::kInf;
using stream::Place;
using stream::Where;

StreamTracker::Impl::Impl(const model::Rig& r, const Options& options, const std::string& overlay)
    : rig(r), o(options), overlay_dir(overlay),
      all_runs(stream::ReadingColumns(r.layout), options.settle_tolerance, options.settle_time, options.max_log_gap),
      right_runs({r.layout.NumJoints() + 1}, options.settle_tolerance, std::min(0.2, options.settle_time),
                 options.max_log_gap),
      left_runs({r.layout.NumJoints() + 2}, options.settle_tolerance, std::min(0.2, options.settle_time),
                options.max_log_gap),
      min_segment(std::min(0.2, options.settle_time)) {
  cams[0] = std::make_unique<stream::CameraState>(*this, 0);
  cams[1] = std::make_unique<stream::CameraState>(*this, 1);
}

StreamTracker::Impl::~Impl() = default;

StreamTracker::StreamTracker(const model::Rig& rig, const Options& options, const std::string& overlay_dir)
    : impl_(std::make_unique<Impl>(rig, options, overlay_dir)) {}
StreamTracker::~StreamTracker() = default;

void StreamTracker::StartFrom(Camera camera, const LensShown& shown) {
  impl_->cams[camera == Camera::kLeft ? 0 : 1]->detector->StartFrom(shown);
}

bool StreamTracker::PushReadings(double t, const std::vector<double>& readings, std::string* error) {
  Impl& m = *impl_;
  if (static_cast<int>(readings.size()) != m.rig.layout.NumReadings()) {
    *error = "a joint reading needs " + std::to_string(m.rig.layout.NumReadings()) + " values, not " +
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
