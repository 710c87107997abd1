#include "tracker/bag_source.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bag/bag.h"
#include "base/numbers.h"
#include "tracker/jpeg.h"

namespace autocal::tracker {
namespace {

std::string Files(const RecordingFiles::Bag& bag) {
  std::string out;
  for (const std::string& f : bag.files) out += (out.empty() ? "" : ", ") + f;
  return out;
}

bool IsJpeg(const std::vector<uint8_t>& d) { return d.size() > 3 && d[0] == 0xFF && d[1] == 0xD8; }

class BagFrameSource : public FrameSource {
 public:
  BagFrameSource(std::unique_ptr<bag::TopicReader> reader, const std::string& where, Pixels pixels)
      : reader_(std::move(reader)), pixels_(pixels) {
    name_ = where + " " + reader_->Topic();
    // Found as the source opens (a .db3 scans its table for them), not when
    // the tracker first asks.
    count_ = static_cast<int>(reader_->Count());
    fps_ = reader_->Rate();
  }

  bool Grab(Frame* frame) override {
    if (!reader_->Next(&message_)) {
      error_ = reader_->Error();
      return false;
    }
    ++index_;
    if (index_ > 0 && !(message_.t > last_t_)) {
      error_ = name_ + ": message " + std::to_string(index_) + "'s header.stamp " + FormatFixed(message_.t, 9) +
               " s does not come after the one before (" + FormatFixed(last_t_, 9) +
               " s): two images with one stamp, or a driver whose stamps go back.";
      return false;
    }
    last_t_ = message_.t;
    frame->index = index_;
    frame->t = message_.t;
    frame->exposure_time = true;
    frame->arrived = message_.arrived;
    return true;
  }

  bool Retrieve(Frame* frame) override {
    const bag::Image& m = message_;
    if (m.compressed) {
      if (IsJpeg(m.data) && jpeg_.Decode(m.data.data(), m.data.size(), pixels_, 0, 0, &frame->image)) return true;
      const cv::Mat bytes(1, static_cast<int>(m.data.size()), CV_8UC1, const_cast<uint8_t*>(m.data.data()));
      frame->image = cv::imdecode(bytes, pixels_ == Pixels::kGrey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
      if (!frame->image.empty()) return true;
      return Fail("its CompressedImage (format '" + m.encoding + "') cannot be decoded (JPEG and PNG are read)");
    }
    return Raw(m, frame);
  }

  bool RetrieveJpeg(Frame* frame) override {
    if (!message_.compressed || !IsJpeg(message_.data)) return false;
    frame->jpeg.assign(message_.data.begin(), message_.data.end());
    return true;
  }

  std::string Damage() const override { return reader_->Damage(); }
  int Count() const override { return count_; }
  double Fps() const override { return fps_; }

 private:
  bool Fail(const std::string& why) {
    error_ = name_ + ": message " + std::to_string(index_) + ": " + why + ".";
    return false;
  }

  bool Raw(const bag::Image& m, Frame* frame) {
    const std::string& e = m.encoding;
    int type, code = -1;  // the OpenCV type of the message's pixels, and the conversion to BGR
    bool grey_input = false;
    if (e == "mono8" || e == "8UC1") {
      type = CV_8UC1, grey_input = true;
    } else if (e == "mono16" || e == "16UC1") {
      type = CV_16UC1, grey_input = true;
    } else if (e == "bgr8" || e == "8UC3") {
      type = CV_8UC3;
    } else if (e == "rgb8") {
      type = CV_8UC3, code = cv::COLOR_RGB2BGR;
    } else if (e == "bgra8") {
      type = CV_8UC4, code = cv::COLOR_BGRA2BGR;
    } else if (e == "rgba8") {
      type = CV_8UC4, code = cv::COLOR_RGBA2BGR;
    } else if (e == "bayer_rggb8") {
      type = CV_8UC1, code = cv::COLOR_BayerBG2BGR;  // OpenCV names the pattern by its second row
    } else if (e == "bayer_bggr8") {
      type = CV_8UC1, code = cv::COLOR_BayerRG2BGR;
    } else if (e == "bayer_gbrg8") {
      type = CV_8UC1, code = cv::COLOR_BayerGR2BGR;
    } else if (e == "bayer_grbg8") {
      type = CV_8UC1, code = cv::COLOR_BayerGB2BGR;
    } else {
      return Fail("its Image encoding '" + e +
                  "' is not read (mono8, mono16, bgr8, rgb8, bgra8, rgba8, bayer_rggb8, bayer_bggr8, bayer_gbrg8, "
                  "bayer_grbg8 are)");
    }
    const size_t row = static_cast<size_t>(m.width) * CV_ELEM_SIZE(type);
    if (m.width == 0 || m.height == 0 || m.step < row || m.data.size() < static_cast<size_t>(m.step) * m.height)
      return Fail("its Image is " + std::to_string(m.width) + " × " + std::to_string(m.height) + " with step " +
                  std::to_string(m.step) + " but holds " + std::to_string(m.data.size()) + " bytes");
    cv::Mat in(static_cast<int>(m.height), static_cast<int>(m.width), type, const_cast<uint8_t*>(m.data.data()),
               m.step);
    if (type == CV_16UC1) {
      in.convertTo(frame->image, CV_8U, 1.0 / 256);
      if (pixels_ == Pixels::kColour) cv::cvtColor(frame->image, frame->image, cv::COLOR_GRAY2BGR);
      return true;
    }
    if (grey_input) {
      if (pixels_ == Pixels::kGrey) in.copyTo(frame->image);
      else cv::cvtColor(in, frame->image, cv::COLOR_GRAY2BGR);
      return true;
    }
    cv::Mat bgr;
    if (code < 0) bgr = in;
    else cv::cvtColor(in, bgr, code);
    if (pixels_ == Pixels::kGrey) cv::cvtColor(bgr, frame->image, cv::COLOR_BGR2GRAY);
    else bgr.copyTo(frame->image);
    return true;
  }

  std::unique_ptr<bag::TopicReader> reader_;
  Pixels pixels_;
  int count_ = -1;
  double fps_ = 0;
  JpegDecoder jpeg_;
  bag::Image message_;
  int index_ = -1;
  double last_t_ = 0;
};

}  // namespace

std::vector<std::string> JointStateNames(const model::RigLayout& layout,
                                         const std::vector<std::pair<std::string, std::string>>& renamed) {
  std::vector<std::string> names = layout.ReadingNames();
  for (size_t c = 0; c < names.size(); ++c) {
    const std::string own = layout.JointName(static_cast<int>(c));
    const auto it = std::find_if(renamed.begin(), renamed.end(), [&](const auto& r) { return r.first == names[c]; });
    if (it != renamed.end()) names[c] = it->second;
    else if (!own.empty()) names[c] = own;
  }
  return names;
}

std::unique_ptr<FrameSource> OpenBagSource(const RecordingFiles::Bag& bag, const std::string& topic,
                                           std::string* error, Pixels pixels) {
  std::unique_ptr<bag::TopicReader> reader = bag::OpenTopic(bag.files, topic, "image", error);
  if (!reader) return nullptr;
  return FramesOf(std::move(reader), Files(bag), pixels);
}

std::unique_ptr<FrameSource> FramesOf(std::unique_ptr<bag::TopicReader> reader, const std::string& where,
                                      Pixels pixels) {
  return std::make_unique<BagFrameSource>(std::move(reader), where, pixels);
}

bool ReadBagLog(const RecordingFiles::Bag& bag, const std::vector<std::string>& columns,
                const model::RigLayout& layout, Table* log, std::string* error, std::string* damage) {
  *log = Table();
  log->header = columns;
  std::unique_ptr<bag::TopicReader> reader = bag::OpenTopic(bag.files, bag.joint_states, "joint_state", error);
  if (!reader) return false;
  // The JointState name of each reading (columns[1…]).
  const int n = static_cast<int>(columns.size()) - 1;
  const std::vector<std::string> names = JointStateNames(layout, bag.joints);
  if (static_cast<int>(names.size()) != n) {
    *error = "ReadBagLog: " + std::to_string(n) + " columns for a rig of " + std::to_string(names.size()) + " readings";
    return false;
  }
  std::map<std::string, int> column_of;
  for (int c = 0; c < n; ++c) column_of[names[c]] = c;
  // Each message kept as its stamp and the (column, position) pairs of the
  // readings it names, in flat arrays: no copy of its names. A publisher
  // sends the same names each time, so each list of names is resolved once.
  std::vector<std::pair<std::vector<std::string>, std::vector<int>>> layouts;
  std::vector<std::string> bag_names;
  std::vector<double> stamps;
  std::vector<size_t> starts;
  std::vector<std::pair<int, double>> values;
  bag::JointState m;
  while (reader->Next(&m)) {
    auto layout_of = std::find_if(layouts.begin(), layouts.end(), [&](const auto& l) { return l.first == m.name; });
    if (layout_of == layouts.end()) {
      std::vector<int> columns_named;
      for (const std::string& name : m.name) {
        if (std::find(bag_names.begin(), bag_names.end(), name) == bag_names.end()) bag_names.push_back(name);
        const auto it = column_of.find(name);
        columns_named.push_back(it == column_of.end() ? -1 : it->second);
      }
      layouts.emplace_back(m.name, std::move(columns_named));
      layout_of = layouts.end() - 1;
    }
    stamps.push_back(m.t);
    starts.push_back(values.size());
    for (size_t i = 0; i < m.name.size(); ++i) {
      const int c = layout_of->second[i];
      if (c < 0) continue;
      if (!std::isfinite(m.position[i])) {
        *error = Files(bag) + ": a JointState on " + reader->Topic() + " at " + FormatFixed(m.t, 9) + " s gives " +
                 m.name[i] + " a position that is not a number.";
        return false;
      }
      values.emplace_back(c, m.position[i]);
    }
  }
  if (!reader->Error().empty()) {
    *error = reader->Error();
    return false;
  }
  if (damage) *damage = reader->Damage();
  starts.push_back(values.size());
  // Record order need not be stamp order when several publishers share the topic.
  std::vector<size_t> order(stamps.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return stamps[a] < stamps[b]; });
  std::vector<double> latest(n, 0.0);
  std::vector<bool> seen(n, false);
  // A fixed-camera rig's camera readings are 0 (model/rig.h) where the bag does not name them.
  if (layout.fixed_cameras)
    for (int c = n - 2; c < n; ++c) seen[c] = true;
  long index = 0;
  for (const size_t k : order) {
    ++index;
    const double t = stamps[k];
    bool any = false;
    for (size_t v = starts[k]; v < starts[k + 1]; ++v)
      latest[values[v].first] = values[v].second, seen[values[v].first] = true, any = true;
    if (!any || std::find(seen.begin(), seen.end(), false) != seen.end()) continue;
    std::vector<double> row{t};
    row.insert(row.end(), latest.begin(), latest.end());
    if (!log->rows.empty() && log->rows.back()[0] == t) log->rows.back() = row;  // one stamp, one row
    else log->rows.push_back(row), log->lines.push_back(static_cast<int>(index));
  }
  std::vector<std::string> missing;
  for (int c = 0; c < n; ++c)
    if (!seen[c]) missing.push_back(names[c] == columns[c + 1] ? names[c] : columns[c + 1] + " (" + names[c] + ")");
  if (!missing.empty()) {
    std::string list, have;
    for (const std::string& s : missing) list += (list.empty() ? "" : ", ") + s;
    for (size_t i = 0; i < bag_names.size() && i < 16; ++i) have += (i ? ", " : "") + bag_names[i];
    if (bag_names.size() > 16) have += ", …";
    *error = Files(bag) + ": the joint states on " + reader->Topic() + " never name " + list +
             (bag_names.empty() ? std::string("; they name no joint at all") : "; they name " + have) +
             ". Say which is which in data.recording.joints, e.g. {" + columns[1] + ": " +
             (bag_names.empty() ? std::string("shoulder_pan_joint") : bag_names.front()) + "}.";
    return false;
  }
  if (log->rows.size() < 2) {
    *error = Files(bag) + ": the joint states on " + reader->Topic() + " give " + std::to_string(log->rows.size()) +
             " complete reading(s); the joint log needs at least two to interpolate between.";
    return false;
  }
  return true;
}

bool WriteRecordingBag(const RecordingFiles& from, const model::RigLayout& layout, const std::string& path,
                       bag::Format format, const RecordingFiles::Bag& topics, std::string* error,
                       const std::function<void(long, long)>& progress) {
  Table log;
  std::vector<std::string> columns{"t"};
  for (std::string& name : layout.ReadingNames()) columns.push_back(std::move(name));
  if (!ReadTable(from.joint_log, columns, &log, error)) return false;
  std::unique_ptr<FrameSource> sources[2] = {OpenSource(from.left_video, from.left_timestamps, error, Pixels::kGrey),
                                             nullptr};
  if (!sources[0]) return false;
  sources[1] = OpenSource(from.right_video, from.right_timestamps, error, Pixels::kGrey);
  if (!sources[1]) return false;
  std::unique_ptr<bag::Writer> writer = bag::CreateWriter(path, format, error);
  if (!writer) return false;
  auto failed = [&] {
    *error = writer->Error();
    return false;
  };
  bag::JointState js;
  js.frame_id = "base";
  js.name = JointStateNames(layout, topics.joints);  // as ReadBagLog finds them
  size_t row = 0;
  // The log rows up to time t (all of them for t = ∞).
  auto rows_until = [&](double t) {
    for (; row < log.rows.size() && log.rows[row][0] <= t; ++row) {
      js.t = log.rows[row][0];
      js.position.assign(log.rows[row].begin() + 1, log.rows[row].end());
      if (!writer->Write(topics.joint_states, js)) return false;
    }
    return true;
  };
  const long total = sources[0]->Count() >= 0 && sources[1]->Count() >= 0
                         ? static_cast<long>(sources[0]->Count()) + sources[1]->Count() : -1;
  long done = 0;
  // Interleaved in time, as a recorder receives them: each camera's next
  // frame, the earlier first, after the log rows before it.
  Frame frames[2];
  bool pending[2] = {sources[0]->Grab(&frames[0]), sources[1]->Grab(&frames[1])};
  bag::Image image;
  while (pending[0] || pending[1]) {
    const int cam = !pending[1] || (pending[0] && frames[0].t <= frames[1].t) ? 0 : 1;
    FrameSource& source = *sources[cam];
    Frame& frame = frames[cam];
    if (!rows_until(frame.t)) return failed();
    const std::string& topic = cam == 0 ? topics.left_image : topics.right_image;
    image.frame_id = cam == 0 ? "left_camera" : "right_camera";
    image.t = frame.t;
    // A video's packet is its JPEG once the source has read one (source.h).
    bool jpeg = source.RetrieveJpeg(&frame);
    if (!jpeg) {
      if (!source.Retrieve(&frame)) break;
      jpeg = source.RetrieveJpeg(&frame);
    }
    if (jpeg) {
      image.compressed = true;
      image.encoding = "jpeg";
      image.width = image.height = image.step = 0;
      image.data = frame.jpeg;
    } else {
      image.compressed = false;
      image.encoding = "mono8";
      image.width = frame.image.cols, image.height = frame.image.rows, image.step = frame.image.cols;
      image.data.resize(static_cast<size_t>(image.step) * image.height);
      for (int r = 0; r < frame.image.rows; ++r)
        std::copy(frame.image.ptr<uint8_t>(r), frame.image.ptr<uint8_t>(r) + frame.image.cols,
                  image.data.begin() + static_cast<long>(r) * image.step);
    }
    // image_transport's name for the compressed form of a topic.
    if (!writer->Write(image.compressed ? topic + "/compressed" : topic, image)) return failed();
    if (progress) progress(++done, total);
    pending[cam] = source.Grab(&frame);
  }
  for (const auto& source : sources)
    if (!source->Error().empty()) {
      *error = source->Error();
      return false;
    }
  if (!rows_until(INFINITY)) return failed();
  if (!writer->Close()) return failed();
  return true;
}

}  // namespace autocal::tracker
