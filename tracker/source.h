// Frame sources: one streaming interface over a video file (decoded with
// FFmpeg's libraries), an image-sequence folder and a live cv::VideoCapture
// device or URL. A source holds one frame at
// a time, never the whole stream.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace autocal::tracker {

struct Frame {
  int index = -1;  // 0, 1, … in stream order
  double t = 0;    // s, on the stream's clock (the timestamp CSV's, the container's, the frame's stamp, or the host's)
  cv::Mat image;   // by Retrieve: grey, or BGR (Pixels)
  // Whether t is when the frame was exposed (a recording's timestamp, or the
  // stamp a camera put in the frame: kExposureMarker) rather than when the
  // host grabbed it. Only exposure times place the moving arm's frames
  // (tracker.motion). A live source sets it in Retrieve.
  bool exposure_time = true;
  // When the frame reached this process (s, the system clock), where the
  // source knows it (a ROS subscription), else NaN: for latency figures.
  double arrived = std::numeric_limits<double>::quiet_NaN();
  // By RetrieveJpeg: the frame as the JPEG image the stream holds it as
  // (an MJPEG packet), for a frame to be held until it can be looked at:
  // under a tenth of its pixels' memory, decoded once, when it is needed.
  std::vector<uint8_t> jpeg;
};

// A live MJPEG frame may carry its exposure time in a JPEG comment (COM)
// segment reading "autocal exposure <seconds>", the middle of the exposure
// on the camera's clock (sim-robot's cameras stamp it on the robot's clock,
// as a camera synchronised to the robot would; docs/ROBOT_PROTOCOL.md).
inline constexpr const char* kExposureMarker = "autocal exposure ";

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Advances to the next frame and sets its index and time, decoding no more
  // than it must. Returns false at the end of the stream or on an error
  // (then Error() is not empty).
  virtual bool Grab(Frame* frame) = 0;
  // The pixels of the frame last grabbed, into frame->image (whose buffer is
  // reused when it has the right size).
  virtual bool Retrieve(Frame* frame) = 0;
  // The frame last grabbed as a whole JPEG image that a JpegDecoder
  // (jpeg.h) reads, into frame->jpeg (whose capacity is reused). False,
  // leaving it as it was, where the stream's frames are not such images:
  // then Retrieve gives the pixels.
  virtual bool RetrieveJpeg(Frame* /*frame*/) { return false; }
  // Frames in the stream when known in advance, else -1 (live sources).
  virtual int Count() const { return -1; }
  // Nominal frame rate when known, else 0.
  virtual double Fps() const { return 0; }
  // The first and last frame times when known in advance (from a timestamp file).
  virtual bool TimeSpan(double* /*first*/, double* /*last*/) const { return false; }
  const std::string& Error() const { return error_; }
  // What damage to the stream's file cost, once read to the end ("" for none;
  // a bag's damaged chunk, bag/bag.h).
  virtual std::string Damage() const { return ""; }
  const std::string& Name() const { return name_; }

 protected:
  std::string error_, name_;
};

// What a source string names: a folder of images (an image sequence, files in
// name order), "camera:N" (device N), a URL with "://" (RTSP, HTTP MJPEG …,
// through FFmpeg) or a GStreamer pipeline ("… ! appsink") — the last three
// live — otherwise a video file. `timestamps` is a CSV with columns t,frame (one row per frame,
// counting from 0); it is required for image sequences and optional for video
// files, whose container's timestamps are used without it. Live sources take
// the host's clock (seconds since the epoch, as a joint logger on the same host
// would write) and ignore `timestamps`; a live MJPEG frame with an exposure
// stamp (kExposureMarker) takes the stamp.
enum class SourceKind { kVideoFile, kImageSequence, kLive };
SourceKind KindOf(const std::string& source);

// What Retrieve gives. kGrey: always a one-channel 8-bit image, taken as
// cheaply as the source allows (a video's full-range luma plane as decoded,
// an image file read grey). kColour: BGR, or grey for a grey image file.
enum class Pixels { kColour, kGrey };

// Opens a source; nullptr with `error` (one sentence naming the file and place)
// on failure.
std::unique_ptr<FrameSource> OpenSource(const std::string& source, const std::string& timestamps,
                                        std::string* error, Pixels pixels = Pixels::kColour);

}  // namespace autocal::tracker
