// ROS 1 bags (format 2.0) through Debian's rosbag_storage: its View reads a
// topic chunk by chunk, in record-time order, one message at a time.
#include "bag/ros1.h"

#include "bag/choose.h"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

namespace autocal::bag::ros1 {

const bool kBuilt = true;

namespace {

constexpr const char* kJointStateType = "sensor_msgs/JointState";
constexpr const char* kImageType = "sensor_msgs/Image";
constexpr const char* kCompressedType = "sensor_msgs/CompressedImage";

// rosbag_storage loads its encryption plugin through pluginlib as a Bag is
// made, opened and destroyed, and pluginlib's class loader is not safe to
// use from two threads at once (two bags opened together die in it). Every
// Bag of this process is made, opened and destroyed under this lock;
// reading from opened bags needs none.
std::mutex& PluginLock() {
  static std::mutex mutex;
  return mutex;
}
struct DestroyLocked {
  void operator()(rosbag::Bag* bag) const {
    const std::lock_guard<std::mutex> lock(PluginLock());
    delete bag;
  }
};
using BagPtr = std::unique_ptr<rosbag::Bag, DestroyLocked>;

// A bag opened at `path` in `mode`; throws as rosbag::Bag::open does.
BagPtr OpenBag(const std::string& path, rosbag::bagmode::BagMode mode) {
  const std::lock_guard<std::mutex> lock(PluginLock());
  // Destroyed by its plain deleter, still under the lock, if open throws.
  auto bag = std::make_unique<rosbag::Bag>();
  bag->open(path, mode);
  return BagPtr(bag.release());
}

// The files opened for reading, each its own Bag (a View reads them together).
bool OpenAll(const std::vector<std::string>& files, std::vector<BagPtr>* bags, std::string* error) {
  for (const std::string& f : files) {
    BagPtr bag;
    try {
      bag = OpenBag(f, rosbag::bagmode::Read);
    } catch (const std::exception& e) {
      *error = f + ": cannot read the ROS 1 bag (" + std::string(e.what()) +
               "); a bag whose recording was cut off needs `rosbag reindex` first.";
      return false;
    }
    bags->push_back(std::move(bag));
  }
  return true;
}

// topic → type over all files.
std::map<std::string, std::string> Topics(const std::vector<BagPtr>& bags) {
  std::map<std::string, std::string> out;
  for (const auto& b : bags) {
    rosbag::View view(*b);
    for (const rosbag::ConnectionInfo* c : view.getConnections()) out[c->topic] = c->datatype;
  }
  return out;
}

bool StampOk(const std_msgs::Header& h, const std::string& files, const std::string& topic, long index,
             std::string* error) {
  if (h.stamp.sec != 0 || h.stamp.nsec != 0) return true;
  *error = files + ": message " + std::to_string(index) + " on " + topic +
           " has a header.stamp of 0, so its time is unknown: the publisher does not stamp its messages (set "
           "header.stamp where it publishes them, then record again).";
  return false;
}

class Ros1TopicReader : public TopicReader {
 public:
  Ros1TopicReader(std::vector<BagPtr> bags, const std::string& files,
                  const std::string& topic, const std::string& type)
      : bags_(std::move(bags)), files_(files) {
    topic_ = topic, type_ = type;
    for (const auto& b : bags_) view_.addQuery(*b, rosbag::TopicQuery(topic));
    count_ = view_.size();
    if (count_ > 1) {
      const double span = (view_.getEndTime() - view_.getBeginTime()).toSec();
      rate_ = span > 0 ? (count_ - 1) / span : 0;
    }
    it_ = view_.begin();
  }

  long Count() const override { return count_; }
  double Rate() const override { return rate_; }

  bool Next(JointState* m) override {
    sensor_msgs::JointState::ConstPtr js;
    if (!Advance(&js)) return false;
    if (!StampOk(js->header, files_, topic_, index_, &error_)) return false;
    m->t = StampSeconds(js->header.stamp.sec, js->header.stamp.nsec);
    m->frame_id = js->header.frame_id;
    m->name = js->name;
    m->position = js->position;
    if (m->position.size() != m->name.size()) {
      error_ = files_ + ": message " + std::to_string(index_) + " on " + topic_ + " has " +
               std::to_string(m->name.size()) + " names and " + std::to_string(m->position.size()) +
               " positions; a JointState needs one position per name.";
      return false;
    }
    return true;
  }

  bool Next(Image* m) override {
    if (type_ == kCompressedType) {
      sensor_msgs::CompressedImage::ConstPtr c;
      if (!Advance(&c)) return false;
      if (!StampOk(c->header, files_, topic_, index_, &error_)) return false;
      m->t = StampSeconds(c->header.stamp.sec, c->header.stamp.nsec);
      m->frame_id = c->header.frame_id;
      m->compressed = true;
      // "jpeg", "png", or image_transport's "mono8; jpeg compressed mono8": the
      // reader tells the codec from the data itself.
      m->encoding = c->format;
      m->width = m->height = m->step = 0;
      m->data.assign(c->data.begin(), c->data.end());
      return true;
    }
    sensor_msgs::Image::ConstPtr im;
    if (!Advance(&im)) return false;
    if (!StampOk(im->header, files_, topic_, index_, &error_)) return false;
    m->t = StampSeconds(im->header.stamp.sec, im->header.stamp.nsec);
    m->frame_id = im->header.frame_id;
    m->compressed = false;
    m->encoding = im->encoding;
    m->width = im->width, m->height = im->height, m->step = im->step;
    m->data.assign(im->data.begin(), im->data.end());
    return true;
  }

 private:
  template <typename T>
  bool Advance(boost::shared_ptr<const T>* out) {
    try {
      if (it_ == view_.end()) return false;
      ++index_;
      *out = it_->instantiate<T>();
      ++it_;
    } catch (const std::exception& e) {
      error_ = files_ + ": message " + std::to_string(index_) + " on " + topic_ + " cannot be read (" + e.what() +
               "); the bag is damaged there.";
      return false;
    }
    if (!*out) {
      error_ = files_ + ": message " + std::to_string(index_) + " on " + topic_ + " is not a " + type_ + ".";
      return false;
    }
    return true;
  }

  std::vector<BagPtr> bags_;
  std::string files_;
  rosbag::View view_;
  rosbag::View::iterator it_;
  long count_ = 0, index_ = -1;
  double rate_ = 0;
};

class Ros1Writer : public Writer {
 public:
  bool Open(const std::string& path) {
    path_ = path;
    try {
      bag_ = OpenBag(path, rosbag::bagmode::Write);
    } catch (const std::exception& e) {
      error_ = path + ": cannot write the bag (" + std::string(e.what()) + ").";
      return false;
    }
    return true;
  }
  bool Write(const std::string& topic, const JointState& m) override {
    sensor_msgs::JointState js;
    Stamp(m.t, m.frame_id, &js.header);
    js.name = m.name;
    js.position = m.position;
    return Put(topic, js.header.stamp, js);
  }
  bool Write(const std::string& topic, const Image& m) override {
    if (m.compressed) {
      sensor_msgs::CompressedImage c;
      Stamp(m.t, m.frame_id, &c.header);
      c.format = m.encoding;
      c.data = m.data;
      return Put(topic, c.header.stamp, c);
    }
    sensor_msgs::Image im;
    Stamp(m.t, m.frame_id, &im.header);
    im.encoding = m.encoding;
    im.width = m.width, im.height = m.height, im.step = m.step;
    im.data = m.data;
    return Put(topic, im.header.stamp, im);
  }
  bool Close() override {
    try {
      const std::lock_guard<std::mutex> lock(PluginLock());
      if (bag_) bag_->close();
    } catch (const std::exception& e) {
      error_ = path_ + ": cannot finish the bag (" + std::string(e.what()) + ").";
      return false;
    }
    return true;
  }

 private:
  static void Stamp(double t, const std::string& frame_id, std_msgs::Header* h) {
    uint32_t sec, nsec;
    SecondsToStamp(t, &sec, &nsec);
    h->stamp = ros::Time(sec, nsec);
    h->frame_id = frame_id;
  }
  template <typename T>
  bool Put(const std::string& topic, const ros::Time& t, const T& message) {
    try {
      // A bag's record time is after its TIME_MIN; a header's stamp may be anything.
      bag_->write(topic, std::max(t, ros::TIME_MIN), message);
    } catch (const std::exception& e) {
      error_ = path_ + ": cannot write to the bag (" + std::string(e.what()) + ").";
      return false;
    }
    return true;
  }

  BagPtr bag_;
  std::string path_;
};

}  // namespace

bool ReadInfo(const std::vector<std::string>& files, Info* info, std::string* error) {
  *info = Info();
  std::vector<BagPtr> bags;
  if (!OpenAll(files, &bags, error)) return false;
  info->files = files;
  std::set<std::string> versions;
  try {
    rosbag::View view;
    for (const auto& b : bags) {
      view.addQuery(*b);
      info->bytes += b->getSize();
      versions.insert(std::to_string(b->getMajorVersion()) + "." + std::to_string(b->getMinorVersion()));
    }
    // Per topic: the count and the time span, from the index (no message is read).
    std::map<std::string, TopicInfo> topics;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      TopicInfo& t = topics[c->topic];
      t.topic = c->topic, t.type = c->datatype;
    }
    for (auto& [name, t] : topics) {
      rosbag::View one;
      for (const auto& b : bags) one.addQuery(*b, rosbag::TopicQuery(name));
      t.count = one.size();
      if (t.count > 0) t.first = one.getBeginTime().toSec(), t.last = one.getEndTime().toSec();
      info->topics.push_back(t);
    }
    info->messages = view.size();
    if (info->messages > 0) info->begin = view.getBeginTime().toSec(), info->end = view.getEndTime().toSec();
  } catch (const std::exception& e) {
    *error = JoinedFiles(files) + ": cannot read the ROS 1 bag's index (" + std::string(e.what()) + ").";
    return false;
  }
  info->format = "ROS 1 bag";
  for (const std::string& v : versions) info->format += " " + v;
  return true;
}

std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, const std::string& topic,
                                       const std::string& kind, std::string* error) {
  std::vector<BagPtr> bags;
  if (!OpenAll(files, &bags, error)) return nullptr;
  const std::map<std::string, std::string> topics = Topics(bags);
  const std::string name =
      ChooseTopic(files, topics, topic, kind,
                  kind == "joint_state" ? std::vector<std::string>{kJointStateType}
                                        : std::vector<std::string>{kImageType, kCompressedType},
                  kind == "joint_state" ? "sensor_msgs/JointState" : "sensor_msgs/Image or CompressedImage", error);
  if (name.empty()) return nullptr;
  const auto found = topics.find(name);
  try {
    return std::make_unique<Ros1TopicReader>(std::move(bags), JoinedFiles(files), name, found->second);
  } catch (const std::exception& e) {
    *error = JoinedFiles(files) + ": cannot read " + name + " (" + std::string(e.what()) + ").";
    return nullptr;
  }
}

std::unique_ptr<Writer> CreateWriter(const std::string& path, std::string* error) {
  auto w = std::make_unique<Ros1Writer>();
  if (!w->Open(path)) {
    *error = w->Error();
    return nullptr;
  }
  return w;
}

}  // namespace autocal::bag::ros1
