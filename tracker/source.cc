#include "tracker/source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "tracker/jpeg.h"
#include "tracker/table.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

namespace autocal::tracker {
namespace {

namespace fs = std::filesystem;

// A video file, demuxed and decoded with FFmpeg's libraries directly rather
// than through cv::VideoCapture: its FFmpeg backend decodes every frame it
// grabs and converts every frame it retrieves to BGR (OpenCV 4.6 ignores
// CAP_PROP_CONVERT_RGB there), so a grey frame cost two conversions. Here a
// grey frame is the decoder's luma plane when that is full-range (MJPEG's
// yuvj formats, grey video), else one swscale pass; and for MJPEG (the
// recordings' codec) a frame is decoded only when it is retrieved, so a frame
// the tracker skips costs a packet read. One
// decoding thread per stream: the tracker runs the two streams at once.
struct AvDeleter {
  void operator()(AVFormatContext* p) const { avformat_close_input(&p); }
  void operator()(AVCodecContext* p) const { avcodec_free_context(&p); }
  void operator()(AVPacket* p) const { av_packet_free(&p); }
  void operator()(AVFrame* p) const { av_frame_free(&p); }
  void operator()(SwsContext* p) const { sws_freeContext(p); }
};
template <typename T>
using AvPtr = std::unique_ptr<T, AvDeleter>;

bool IsFullRangeLuma(const AVFrame& f) {
  switch (f.format) {
    case AV_PIX_FMT_GRAY8:
    case AV_PIX_FMT_YUVJ420P:
    case AV_PIX_FMT_YUVJ422P:
    case AV_PIX_FMT_YUVJ444P:
    case AV_PIX_FMT_YUVJ440P:
    case AV_PIX_FMT_YUVJ411P:
      return true;
    case AV_PIX_FMT_YUV420P:
    case AV_PIX_FMT_YUV422P:
    case AV_PIX_FMT_YUV444P:
    case AV_PIX_FMT_YUV440P:
    case AV_PIX_FMT_YUV411P:
    case AV_PIX_FMT_NV12:
    case AV_PIX_FMT_NV21:
      return f.color_range == AVCOL_RANGE_JPEG;
    default:
      return false;
  }
}

class VideoFileSource : public FrameSource {
 public:
  explicit VideoFileSource(Pixels pixels) : pixels_(pixels) {}

  bool Open(const std::string& path, const std::string& timestamps, std::string* error) {
    name_ = path;
    if (!timestamps.empty() && !ReadFrameTimestamps(timestamps, &stamps_, error)) return false;
    if (!fs::is_regular_file(path)) {
      *error = CannotOpen(path, "the video");
      return false;
    }
    // Our own sentences name the file and frame; FFmpeg's log would only add
    // lines to the terminal.
    av_log_set_level(AV_LOG_FATAL);
    const std::string unreadable = path + ": cannot open the video (unreadable, or a codec FFmpeg lacks).";
    AVFormatContext* format = nullptr;
    if (avformat_open_input(&format, path.c_str(), nullptr, nullptr) < 0) {
      *error = unreadable;
      return false;
    }
    format_.reset(format);
    const AVCodec* codec = nullptr;
    if (avformat_find_stream_info(format, nullptr) < 0 ||
        (stream_ = av_find_best_stream(format, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0)) < 0 || codec == nullptr) {
      *error = unreadable;
      return false;
    }
    const AVStream* st = format->streams[stream_];
    codec_.reset(avcodec_alloc_context3(codec));
    if (!codec_ || avcodec_parameters_to_context(codec_.get(), st->codecpar) < 0) {
      *error = unreadable;
      return false;
    }
    codec_->thread_count = 1;
    if (avcodec_open2(codec_.get(), codec, nullptr) < 0) {
      *error = unreadable;
      return false;
    }
    // A frame is decoded only when retrieved where no later frame depends on
    // it: MJPEG, whose every packet is a whole JPEG image. (FFV1, though
    // "intra-only", carries its context model from frame to frame between
    // key frames.)
    lazy_ = codec_->codec_id == AV_CODEC_ID_MJPEG;
    packet_.reset(av_packet_alloc());
    decoded_.reset(av_frame_alloc());
    time_base_ = av_q2d(st->time_base);
    start_ = st->start_time == AV_NOPTS_VALUE ? 0 : st->start_time;
    const AVRational rate = st->r_frame_rate.num > 0 ? st->r_frame_rate : st->avg_frame_rate;
    fps_ = rate.num > 0 && rate.den > 0 ? av_q2d(rate) : 0;
    use_stamps_ = !timestamps.empty();
    if (use_stamps_) {
      count_ = static_cast<int>(stamps_.rows.size());
    } else if (st->nb_frames > 0) {
      count_ = static_cast<int>(st->nb_frames);
    } else {
      const double duration = st->duration != AV_NOPTS_VALUE ? st->duration * time_base_
                              : format->duration != AV_NOPTS_VALUE ? format->duration / double(AV_TIME_BASE) : 0;
      count_ = duration > 0 && fps_ > 0 ? static_cast<int>(std::floor(duration * fps_ + 0.5)) : -1;
    }
    return true;
  }

  bool Grab(Frame* frame) override {
    const int next = frame_ + 1;
    if (use_stamps_ && next == static_cast<int>(stamps_.rows.size())) {
      // Every listed frame was read; a frame more means the lists disagree.
      int64_t ignored;
      if (Advance(&ignored))
        error_ = name_ + ": the video has more frames than the " + std::to_string(next) +
                 " its timestamp file lists; one timestamp row per frame.";
      return false;
    }
    int64_t pts;
    if (!Advance(&pts)) {
      if (!error_.empty()) return false;
      if (use_stamps_)
        error_ = name_ + ": the video ends at frame " + std::to_string(next) + " but its timestamps list " +
                 std::to_string(stamps_.rows.size()) + " frames (truncated or unreadable?).";
      else if (next == 0)
        error_ = name_ + ": no frame could be decoded (unreadable video?).";
      return false;
    }
    frame_ = next;
    double t;
    if (use_stamps_) {
      t = stamps_.rows[frame_][0];
    } else {
      t = pts == AV_NOPTS_VALUE ? 0 : (pts - start_) * time_base_;
      if (frame_ > 0 && !(t > last_t_)) {
        error_ = name_ + ": frame " + std::to_string(frame_) + ": the container's timestamp " + std::to_string(t) +
                 " s does not increase; give the video a timestamp CSV.";
        return false;
      }
    }
    last_t_ = t;
    frame->index = frame_;
    frame->t = t;
    return true;
  }

  bool Retrieve(Frame* frame) override {
    if (lazy_ && !have_frame_) {
      // The packet Grab read, decoded now. A grey frame of MJPEG is a JPEG
      // decoded grey by libjpeg-turbo (JpegDecoder), which skips the chroma
      // planes' inverse DCT that libavcodec's decoder always does
      // (docs/PERFORMANCE.md: a track decoding every frame, 2.81–3.01 s
      // against 3.13–3.51 s). A packet it cannot read goes to libavcodec.
      if (pixels_ == Pixels::kGrey && codec_->codec_id == AV_CODEC_ID_MJPEG) {
        if (jpeg_.Decode(packet_->data, static_cast<size_t>(packet_->size), pixels_, codec_->width, codec_->height,
                         &frame->image)) {
          jpeg_reads_ = jpeg_reads_ != Reads::kNo ? Reads::kYes : Reads::kNo;
          return true;
        }
        jpeg_reads_ = Reads::kNo;
      }
      have_frame_ = avcodec_send_packet(codec_.get(), packet_.get()) >= 0 &&
                    avcodec_receive_frame(codec_.get(), decoded_.get()) >= 0;
      av_packet_unref(packet_.get());
    }
    if (have_frame_ && Convert(*decoded_, &frame->image)) return true;
    error_ = name_ + ": frame " + std::to_string(frame_) + " cannot be decoded (corrupt video?).";
    return false;
  }
  // An MJPEG packet, once libjpeg has read one of the stream's (Retrieve):
  // the packets it cannot read (Huffman tables left out, say) go to
  // libavcodec, and so does every packet after one of them.
  bool RetrieveJpeg(Frame* frame) override {
    if (!lazy_ || have_frame_ || jpeg_reads_ != Reads::kYes || packet_->size <= 0) return false;
    frame->jpeg.assign(packet_->data, packet_->data + packet_->size);
    return true;
  }
  int Count() const override { return count_; }
  double Fps() const override { return fps_; }
  bool TimeSpan(double* first, double* last) const override {
    if (!use_stamps_) return false;
    *first = stamps_.rows.front()[0], *last = stamps_.rows.back()[0];
    return true;
  }

 private:
  // The next packet of the video stream into packet_.
  bool ReadPacket() {
    av_packet_unref(packet_.get());
    while (av_read_frame(format_.get(), packet_.get()) >= 0) {
      if (packet_->stream_index == stream_) return true;
      av_packet_unref(packet_.get());
    }
    return false;
  }
  // Moves to the next frame and gives its presentation time stamp: an MJPEG
  // stream's next packet (decoded in Retrieve), else the decoder's next frame.
  bool Advance(int64_t* pts) {
    have_frame_ = false;
    if (lazy_) {
      if (!ReadPacket()) return false;
      *pts = packet_->pts != AV_NOPTS_VALUE ? packet_->pts : packet_->dts;
      return true;
    }
    for (;;) {
      const int got = avcodec_receive_frame(codec_.get(), decoded_.get());
      if (got >= 0) {
        have_frame_ = true;
        *pts = decoded_->best_effort_timestamp;
        return true;
      }
      if (got == AVERROR_EOF) return false;
      if (got != AVERROR(EAGAIN)) {
        error_ = name_ + ": frame " + std::to_string(frame_ + 1) + " cannot be decoded (corrupt video?).";
        return false;
      }
      if (flushed_) return false;
      if (ReadPacket()) {
        const int sent = avcodec_send_packet(codec_.get(), packet_.get());
        av_packet_unref(packet_.get());
        if (sent < 0 && sent != AVERROR(EAGAIN)) {
          error_ = name_ + ": frame " + std::to_string(frame_ + 1) + " cannot be decoded (corrupt video?).";
          return false;
        }
      } else {
        avcodec_send_packet(codec_.get(), nullptr);  // the end: the decoder gives what it holds
        flushed_ = true;
      }
    }
  }
  // The decoded picture as the frame's image: grey, or BGR.
  bool Convert(const AVFrame& f, cv::Mat* image) {
    if (f.width <= 0 || f.height <= 0) return false;
    if (pixels_ == Pixels::kGrey && IsFullRangeLuma(f)) {
      cv::Mat(f.height, f.width, CV_8UC1, f.data[0], f.linesize[0]).copyTo(*image);
      return true;
    }
    const bool grey = pixels_ == Pixels::kGrey;
    sws_.reset(sws_getCachedContext(sws_.release(), f.width, f.height, static_cast<AVPixelFormat>(f.format), f.width,
                                    f.height, grey ? AV_PIX_FMT_GRAY8 : AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr,
                                    nullptr, nullptr));
    if (!sws_) return false;
    image->create(f.height, f.width, grey ? CV_8UC1 : CV_8UC3);
    uint8_t* out[4] = {image->data, nullptr, nullptr, nullptr};
    int out_step[4] = {static_cast<int>(image->step[0]), 0, 0, 0};
    return sws_scale(sws_.get(), f.data, f.linesize, 0, f.height, out, out_step) == f.height;
  }

  Pixels pixels_;
  JpegDecoder jpeg_;
  // Whether libjpeg reads this stream's packets: unknown until one is retrieved.
  enum class Reads { kUnknown, kYes, kNo } jpeg_reads_ = Reads::kUnknown;
  AvPtr<AVFormatContext> format_;
  AvPtr<AVCodecContext> codec_;
  AvPtr<AVPacket> packet_;
  AvPtr<AVFrame> decoded_;
  AvPtr<SwsContext> sws_;
  int stream_ = -1;
  bool lazy_ = false, have_frame_ = false, flushed_ = false;
  double time_base_ = 0;
  int64_t start_ = 0;
  Table stamps_;
  bool use_stamps_ = false;
  int frame_ = -1, count_ = -1;
  double fps_ = 0, last_t_ = 0;
};

class ImageSequenceSource : public FrameSource {
 public:
  explicit ImageSequenceSource(Pixels pixels) : pixels_(pixels) {}
  bool Open(const std::string& folder, const std::string& timestamps, std::string* error) {
    name_ = folder;
    static const std::vector<std::string> kImage{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".pgm", ".ppm"};
    for (const auto& entry : fs::directory_iterator(folder)) {
      std::string ext = entry.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (entry.is_regular_file() && std::find(kImage.begin(), kImage.end(), ext) != kImage.end())
        files_.push_back(entry.path().string());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) {
      *error = folder + ": the folder holds no images (.png, .jpg, .bmp, .tif, .pgm, .ppm).";
      return false;
    }
    if (timestamps.empty()) {
      *error = folder + ": an image sequence needs a timestamp CSV (columns t,frame) in data.recording.";
      return false;
    }
    if (!ReadFrameTimestamps(timestamps, &stamps_, error)) return false;
    if (stamps_.rows.size() != files_.size()) {
      *error = timestamps + ": " + std::to_string(stamps_.rows.size()) + " timestamp rows, but " + folder + " holds " +
               std::to_string(files_.size()) + " images; one row per image, in name order.";
      return false;
    }
    return true;
  }
  bool Grab(Frame* frame) override {
    if (frame_ + 1 >= static_cast<int>(files_.size())) return false;
    ++frame_;
    frame->index = frame_;
    frame->t = stamps_.rows[frame_][0];
    return true;
  }
  bool Retrieve(Frame* frame) override {
    frame->image = cv::imread(files_[frame_], pixels_ == Pixels::kGrey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_ANYCOLOR);
    if (!frame->image.empty()) return true;
    error_ = files_[frame_] + ": cannot read the image (frame " + std::to_string(frame_) + ").";
    return false;
  }
  int Count() const override { return static_cast<int>(files_.size()); }
  bool TimeSpan(double* first, double* last) const override {
    *first = stamps_.rows.front()[0], *last = stamps_.rows.back()[0];
    return true;
  }

 private:
  Pixels pixels_;
  std::vector<std::string> files_;
  Table stamps_;
  int frame_ = -1;
};

// A GStreamer pipeline: elements joined by " ! " (… ! appsink).
bool IsPipeline(const std::string& source) { return source.find(" ! ") != std::string::npos; }

class LiveSource : public FrameSource {
 public:
  explicit LiveSource(Pixels pixels) : pixels_(pixels) {}
  bool Open(const std::string& source, std::string* error) {
    name_ = source;
    bool ok;
    if (source.rfind("camera:", 0) == 0) {
      int device = -1;
      try {
        size_t used = 0;
        device = std::stoi(source.substr(7), &used);
        if (used != source.size() - 7) device = -1;
      } catch (const std::exception&) {
      }
      if (device < 0) {
        *error = source + ": a device is written camera:N with N = 0, 1, ….";
        return false;
      }
      ok = cap_.open(device);
    } else if (IsPipeline(source)) {
      ok = cap_.open(source, cv::CAP_GSTREAMER);
    } else {
      ok = cap_.open(source, cv::CAP_FFMPEG);  // RTSP, HTTP (MJPEG) …
      // An MJPEG stream's packets are whole JPEGs: taken raw, they are
      // decoded here (grey without a colour conversion) and keep their
      // comment segments, where a camera may have put the exposure time.
      if (ok && cap_.isOpened() && cap_.set(cv::CAP_PROP_FORMAT, -1)) {
        cv::Mat packet;
        raw_ = cap_.read(packet) && packet.total() > 2 && packet.data[0] == 0xFF && packet.data[1] == 0xD8;
        if (!raw_) {
          cap_.release();  // not MJPEG: decoded by the capture, opened afresh
          ok = cap_.open(source, cv::CAP_FFMPEG);
        }
      }
    }
    if (!ok || !cap_.isOpened()) {
      *error = source + ": cannot open the live source (no such device, or the URL does not answer).";
      return false;
    }
    return true;
  }
  bool Grab(Frame* frame) override {
    if (!cap_.grab()) {
      error_ = name_ + ": the live source stopped delivering frames.";
      return false;
    }
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    frame->index = ++frame_;
    frame->t = std::chrono::duration<double>(now).count();
    frame->exposure_time = false;
    return true;
  }
  bool Retrieve(Frame* frame) override {
    if (raw_) {
      double exposure;
      if (cap_.retrieve(packet_) && jpeg_.Decode(packet_.data, packet_.total(), pixels_, 0, 0, &frame->image, &exposure)) {
        if (std::isfinite(exposure)) frame->t = exposure, frame->exposure_time = true;
        return true;
      }
      error_ = name_ + ": frame " + std::to_string(frame_) + " is not a JPEG libjpeg reads.";
      return false;
    }
    if (cap_.retrieve(pixels_ == Pixels::kGrey ? decoded_ : frame->image)) {
      if (pixels_ == Pixels::kGrey && !decoded_.empty()) {
        if (decoded_.channels() == 1) decoded_.copyTo(frame->image);
        else cv::cvtColor(decoded_, frame->image, cv::COLOR_BGR2GRAY);
      }
      if (!frame->image.empty()) return true;
    }
    error_ = name_ + ": frame " + std::to_string(frame_) + " cannot be decoded.";
    return false;
  }
  double Fps() const override { return cap_.get(cv::CAP_PROP_FPS); }

 private:
  Pixels pixels_;
  cv::Mat decoded_;  // the capture's BGR frame, for a grey source
  bool raw_ = false;  // MJPEG packets, decoded by jpeg_
  cv::Mat packet_;
  JpegDecoder jpeg_;
  mutable cv::VideoCapture cap_;
  int frame_ = -1;
};

}  // namespace

SourceKind KindOf(const std::string& source) {
  if (source.rfind("camera:", 0) == 0 || source.find("://") != std::string::npos || IsPipeline(source))
    return SourceKind::kLive;
  std::error_code ec;
  if (fs::is_directory(source, ec)) return SourceKind::kImageSequence;
  return SourceKind::kVideoFile;
}

std::unique_ptr<FrameSource> OpenSource(const std::string& source, const std::string& timestamps, std::string* error,
                                        Pixels pixels) {
  switch (KindOf(source)) {
    case SourceKind::kLive: {
      auto s = std::make_unique<LiveSource>(pixels);
      if (!s->Open(source, error)) return nullptr;
      return s;
    }
    case SourceKind::kImageSequence: {
      auto s = std::make_unique<ImageSequenceSource>(pixels);
      if (!s->Open(source, timestamps, error)) return nullptr;
      return s;
    }
    case SourceKind::kVideoFile: {
      auto s = std::make_unique<VideoFileSource>(pixels);
      if (!s->Open(source, timestamps, error)) return nullptr;
      return s;
    }
  }
  return nullptr;
}

}  // namespace autocal::tracker
