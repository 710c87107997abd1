// live::Robot over ROS 1 (ros1.h): joint states and images subscribed,
// moves published as trajectory_msgs/JointTrajectory.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>

#include <ros/master.h>
#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "bag/bag.h"
#include "base/numbers.h"
#include "robot/client.h"
#include "ros1/node.h"
#include "ros1/ros1.h"
#include "tracker/bag_source.h"

namespace autocal::ros1 {
namespace {

constexpr double kSilence = 1.0;    // s without an image before a camera counts as stopped
constexpr size_t kQueue = 60;       // images held for the tracker (2 s at 30 fps); older ones are dropped
constexpr double kHistory = 10.0;   // s of joint states held for the settle test

std::string List(const std::vector<std::string>& names, size_t at_most = 16) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < at_most; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > at_most) out += ", …";
  return out;
}

// The type the master says `topic` is published with ("" when nothing publishes it).
std::string TopicType(const std::string& topic) {
  ros::master::V_TopicInfo topics;
  if (!ros::master::getTopics(topics)) return "";
  for (const ros::master::TopicInfo& t : topics)
    if (t.name == topic) return t.datatype;
  return "";
}

// One camera's image topic as it comes, for the tracker's frame source
// (tracker::FramesOf): each message in turn, waiting up to kSilence for the
// next.
class ImageTopic final : public bag::TopicReader {
 public:
  struct Queue {
    std::mutex mutex;
    std::condition_variable ready;
    std::deque<bag::Image> images;
    long dropped = 0;
  };

  ImageTopic(ros::NodeHandle& nh, const std::string& topic, const std::string& type)
      : queue_(std::make_shared<Queue>()) {
    topic_ = topic, type_ = type;
    std::shared_ptr<Queue> q = queue_;
    auto push = [q](bag::Image&& image) {
      image.arrived = robot::HostNow();
      {
        std::lock_guard<std::mutex> lock(q->mutex);
        q->images.push_back(std::move(image));
        if (q->images.size() > kQueue) q->images.pop_front(), ++q->dropped;
      }
      q->ready.notify_one();
    };
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    if (type == "sensor_msgs/CompressedImage") {
      subscriber_ = nh.subscribe<sensor_msgs::CompressedImage>(
          topic, kQueue,
          boost::function<void(const sensor_msgs::CompressedImageConstPtr&)>(
              [push](const sensor_msgs::CompressedImageConstPtr& m) {
                bag::Image image;
                image.t = bag::StampSeconds(m->header.stamp.sec, m->header.stamp.nsec);
                image.frame_id = m->header.frame_id;
                image.compressed = true;
                image.encoding = m->format;
                image.data = m->data;
                push(std::move(image));
              }),
          ros::VoidConstPtr(), hints);
    } else {
      subscriber_ = nh.subscribe<sensor_msgs::Image>(
          topic, kQueue,
          boost::function<void(const sensor_msgs::ImageConstPtr&)>([push](const sensor_msgs::ImageConstPtr& m) {
            bag::Image image;
            image.t = bag::StampSeconds(m->header.stamp.sec, m->header.stamp.nsec);
            image.frame_id = m->header.frame_id;
            image.encoding = m->encoding;
            image.width = m->width, image.height = m->height, image.step = m->step;
            image.data = m->data;
            push(std::move(image));
          }),
          ros::VoidConstPtr(), hints);
    }
  }
  ~ImageTopic() override { subscriber_.shutdown(); }

  // Whether an image comes within `timeout` s.
  bool WaitForFirst(double timeout) {
    std::unique_lock<std::mutex> lock(queue_->mutex);
    return queue_->ready.wait_for(lock, std::chrono::duration<double>(timeout), [&] { return !queue_->images.empty(); });
  }

  bool Next(bag::JointState*) override {
    error_ = topic_ + " holds images, not joint states";
    return false;
  }
  bool Next(bag::Image* message) override {
    std::unique_lock<std::mutex> lock(queue_->mutex);
    if (!queue_->ready.wait_for(lock, std::chrono::duration<double>(kSilence),
                                [&] { return !queue_->images.empty(); })) {
      error_ = "no image on " + topic_ + " for " + FormatNumber(kSilence, 2) + " s";
      return false;
    }
    *message = std::move(queue_->images.front());
    queue_->images.pop_front();
    if (message->t == 0) {
      error_ = topic_ + ": an image stamped 0; the camera driver must stamp its images (header.stamp)";
      return false;
    }
    return true;
  }
  long Count() const override { return -1; }
  double Rate() const override { return 0; }
  std::string Damage() const override {
    std::lock_guard<std::mutex> lock(queue_->mutex);
    return queue_->dropped == 0 ? ""
                                : std::to_string(queue_->dropped) + " images on " + topic_ +
                                      " dropped: they came faster than they were tracked";
  }

 private:
  std::shared_ptr<Queue> queue_;
  ros::Subscriber subscriber_;
};

class RosRobot final : public live::Robot {
 public:
  RosRobot(const live::LiveOptions& o, const model::RigLayout& layout)
      : o_(o), layout_(layout), names_(tracker::JointStateNames(layout, o.ros.joints)),
        nj_(layout.NumJoints()) {}
  ~RosRobot() override { Close(); }

  std::string Address() const override {
    const char* master = std::getenv("ROS_MASTER_URI");
    return std::string("ROS master ") + (master ? master : "(ROS_MASTER_URI unset)") + ", " + o_.ros.joint_states;
  }
  void OnState(std::function<void(const robot::State&)> state) override { state_ = std::move(state); }
  void OnProblem(std::function<void(const std::string&)> problem) override { problem_ = std::move(problem); }

  bool Connect(int joints, int camera_axes, double timeout, std::string* error) override {
    if (joints != nj_ || camera_axes != 2) {
      *error = "the ROS robot was set up for " + std::to_string(nj_) + " joints";
      return false;
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    if (!StartNode("autocal_live", timeout, error)) return false;
    const std::string& topic = o_.ros.joint_states;
    if (const std::string type = TopicType(topic); !type.empty() && type != "sensor_msgs/JointState") {
      *error = topic + " is a " + type + ", not a sensor_msgs/JointState (live.robot.ros.joint_states names the topic)";
      return false;
    }
    nh_ = std::make_unique<ros::NodeHandle>();
    seen_.assign(names_.size(), 0);
    latest_.assign(names_.size(), 0.0);
    // A fixed-camera rig's camera readings are 0 (model/rig.h), as in a bag.
    if (layout_.fixed_cameras) seen_[names_.size() - 2] = seen_[names_.size() - 1] = 1;
    joint_sub_ = nh_->subscribe(topic, 400, &RosRobot::OnJointState, this, ros::TransportHints().tcpNoDelay());
    arm_pub_ = nh_->advertise<trajectory_msgs::JointTrajectory>(o_.ros.command, 10);
    if (HeadApart()) head_pub_ = nh_->advertise<trajectory_msgs::JointTrajectory>(o_.ros.head_command, 10);
    spinner_ = std::make_unique<ros::AsyncSpinner>(2);
    spinner_->start();
    // The first whole state.
    {
      std::unique_lock<std::mutex> lock(mutex_);
      arrived_.wait_until(lock, until, [&] { return !states_.empty(); });
      if (states_.empty()) {
        if (messages_ == 0) {
          *error = "no sensor_msgs/JointState came on " + topic + " within " + FormatNumber(timeout, 3) +
                   " s (`rostopic list` shows what is published; live.robot.ros.joint_states names the topic)";
        } else {
          std::vector<std::string> missing;
          for (size_t c = 0; c < names_.size(); ++c)
            if (!seen_[c]) missing.push_back(names_[c]);
          const std::vector<std::string> readings = layout_.ReadingNames();
          *error = "the joint states on " + topic + " never name " + List(missing) + "; they name " +
                   List(heard_) + ". Say which is which in live.robot.ros.joints, e.g. {" + readings[0] + ": " +
                   (heard_.empty() ? std::string("shoulder_pan_joint") : heard_.front()) + "}";
        }
        return false;
      }
    }
    // A move published before the controller has connected is lost.
    auto subscribed = [&] {
      return arm_pub_.getNumSubscribers() > 0 && (!HeadApart() || head_pub_.getNumSubscribers() > 0);
    };
    while (!subscribed() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (!subscribed()) {
      const std::string& missing = arm_pub_.getNumSubscribers() == 0 ? o_.ros.command : o_.ros.head_command;
      *error = "nothing subscribes to " + missing + " within " + FormatNumber(timeout, 3) +
               " s: is the controller running? (live.robot.ros.command, and head_command for the cameras' axes, "
               "name its trajectory_msgs/JointTrajectory topic)";
      return false;
    }
    connected_ = true;
    return true;
  }
  bool connected() const override { return connected_ && ros::ok(); }
  std::string Name() const override { return "the ROS robot"; }

  // ROS time is the shared clock, but the robot's stamps may come from
  // another machine's: its clock minus this host's is the largest stamp
  // less arrival time over a second of states (the least delayed one),
  // known to the spread of the delays (the median's distance from it).
  bool EstimateClockOffset(double* offset, double* uncertainty, std::string* error) override {
    std::unique_lock<std::mutex> lock(mutex_);
    arrived_.wait_for(lock, std::chrono::seconds(2), [&] { return ahead_.size() >= 50; });
    if (ahead_.empty()) {
      *error = "no joint states came to measure its clock by";
      return false;
    }
    std::vector<double> a(ahead_.begin(), ahead_.end());
    std::sort(a.begin(), a.end());
    *offset = a.back();
    *uncertainty = a.back() - a[a.size() / 2];
    offset_ = *offset;
    return true;
  }

  long SendMove(const Eigen::VectorXd& q) override {
    if (!connected()) return -1;
    const bool cameras = !layout_.fixed_cameras;
    double travel = 0;
    long id;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const Eigen::VectorXd& now = states_.back().second;
      for (int k = 0; k < q.size(); ++k)
        if (k < nj_ || cameras) travel = std::max(travel, std::abs(q[k] - now[k]));
      target_ = q;
      sent_at_ = states_.back().first;
      id = ++moves_;
    }
    auto message = [&](int from, int to) {
      trajectory_msgs::JointTrajectory m;  // header.stamp 0: start now
      trajectory_msgs::JointTrajectoryPoint p;
      for (int k = from; k < to; ++k) m.joint_names.push_back(names_[k]), p.positions.push_back(q[k]);
      p.time_from_start = ros::Duration(std::max(0.5, travel / o_.ros.speed));
      m.points.push_back(p);
      return m;
    };
    const int n = static_cast<int>(q.size());
    if (!cameras) {
      arm_pub_.publish(message(0, nj_));
    } else if (HeadApart()) {
      arm_pub_.publish(message(0, nj_));
      head_pub_.publish(message(nj_, n));
    } else {
      arm_pub_.publish(message(0, n));
    }
    return id;
  }

  MoveEnd WaitForMove(long id, double robot_timeout, double host_timeout, std::string* reason,
                      const std::function<bool()>& keep_going) override {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(host_timeout);
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      if (id != moves_) return MoveEnd::kDisconnected;  // not the move in hand
      if (Reached()) return MoveEnd::kReached;
      if (states_.back().first - sent_at_ > robot_timeout || std::chrono::steady_clock::now() > give_up) {
        *reason = "not within " + FormatNumber(o_.ros.tolerance, 3) + " rad of its target";
        return MoveEnd::kTimedOut;
      }
      if (!connected()) return MoveEnd::kDisconnected;
      lock.unlock();
      if (!keep_going()) return MoveEnd::kStopped;
      lock.lock();
      arrived_.wait_for(lock, std::chrono::milliseconds(50));
    }
  }

  void WaitForRobotTime(double t, double host_timeout, const std::function<bool()>& keep_going) override {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(host_timeout);
    std::unique_lock<std::mutex> lock(mutex_);
    while (states_.back().first < t && connected() && std::chrono::steady_clock::now() < give_up) {
      lock.unlock();
      if (!keep_going()) return;
      lock.lock();
      arrived_.wait_for(lock, std::chrono::milliseconds(50));
    }
  }
  double LastStateTime() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_.empty() ? std::numeric_limits<double>::quiet_NaN() : states_.back().first;
  }
  double RobotTimeAt(double host_time) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::isfinite(offset_) ? host_time + offset_ : std::numeric_limits<double>::quiet_NaN();
  }
  void Close() override {
    connected_ = false;
    if (spinner_) spinner_->stop();
    joint_sub_.shutdown();
    arm_pub_.shutdown();
    head_pub_.shutdown();
    spinner_.reset();
  }

  std::unique_ptr<tracker::FrameSource> OpenCamera(tracker::Camera camera, std::string* error) override {
    if (!nh_) {
      *error = "not connected";
      return nullptr;
    }
    const std::string& given = camera == tracker::Camera::kLeft ? o_.ros.left_image : o_.ros.right_image;
    // The topic itself, or image_transport's compressed one beside it (as a bag is read).
    std::string topic = given, type = TopicType(given);
    if (type.empty() && !(type = TopicType(given + "/compressed")).empty()) topic = given + "/compressed";
    if (type.empty()) {
      *error = "nothing publishes " + given + " (nor " + given + "/compressed)";
      return nullptr;
    }
    if (type != "sensor_msgs/Image" && type != "sensor_msgs/CompressedImage") {
      *error = topic + " is a " + type + ", not a sensor_msgs/Image or CompressedImage";
      return nullptr;
    }
    auto reader = std::make_unique<ImageTopic>(*nh_, topic, type);
    // A camera counts as there once it delivers.
    if (!reader->WaitForFirst(kSilence)) {
      *error = "no image on " + topic + " for " + FormatNumber(kSilence, 2) + " s";
      return nullptr;
    }
    return tracker::FramesOf(std::move(reader), "ROS");
  }

 private:
  bool HeadApart() const { return !o_.ros.head_command.empty() && !layout_.fixed_cameras; }

  // Every reading within tolerance of the target in each state since the
  // move was sent, over `settle` s of stamps up to the latest (mutex_ held).
  bool Reached() const {
    if (target_.size() == 0) return false;
    const double last = states_.back().first;
    for (auto s = states_.rbegin(); s != states_.rend() && s->first > sent_at_; ++s) {
      if ((s->second - target_).cwiseAbs().maxCoeff() > o_.ros.tolerance) return false;
      if (last - s->first >= o_.ros.settle) return true;
    }
    return false;
  }

  void OnJointState(const sensor_msgs::JointStateConstPtr& m) {
    const double arrived = robot::HostNow();
    robot::State state;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++messages_;
      // Each list of names resolved once: a publisher sends the same each time.
      auto columns = std::find_if(layouts_.begin(), layouts_.end(), [&](const auto& l) { return l.first == m->name; });
      if (columns == layouts_.end()) {
        std::vector<int> c;
        for (const std::string& name : m->name) {
          if (std::find(heard_.begin(), heard_.end(), name) == heard_.end()) heard_.push_back(name);
          const auto it = std::find(names_.begin(), names_.end(), name);
          c.push_back(it == names_.end() ? -1 : static_cast<int>(it - names_.begin()));
        }
        layouts_.emplace_back(m->name, std::move(c));
        columns = layouts_.end() - 1;
      }
      bool any = false;
      for (size_t i = 0; i < m->name.size() && i < m->position.size(); ++i) {
        const int c = columns->second[i];
        if (c < 0 || !std::isfinite(m->position[i])) continue;
        latest_[c] = m->position[i], seen_[c] = 1, any = true;
      }
      if (!any || std::find(seen_.begin(), seen_.end(), 0) != seen_.end()) return;
      double t = bag::StampSeconds(m->header.stamp.sec, m->header.stamp.nsec);
      if (t == 0 && unstamped_++ == 0 && problem_)
        problem_("joint states stamped 0 on " + o_.ros.joint_states + "; they are timed by their arrival");
      if (t == 0) t = arrived + (std::isfinite(offset_) ? offset_ : 0.0);
      if (!states_.empty() && t <= states_.back().first) return;  // one stamp, one state
      Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(latest_.data(), static_cast<Eigen::Index>(latest_.size()));
      states_.emplace_back(t, q);
      while (states_.front().first < t - kHistory) states_.pop_front();
      ahead_.push_back(t - arrived);
      if (ahead_.size() > 200) ahead_.pop_front();
      state.t = t;
      state.joints.assign(latest_.begin(), latest_.begin() + nj_);
      state.cameras.assign(latest_.begin() + nj_, latest_.end());
      state.moving = target_.size() > 0 && (q - target_).cwiseAbs().maxCoeff() > o_.ros.tolerance;
    }
    arrived_.notify_all();
    if (state_) state_(state);
  }

  const live::LiveOptions o_;
  const model::RigLayout layout_;
  const std::vector<std::string> names_;  // the JointState name of each reading
  const int nj_;
  std::function<void(const robot::State&)> state_;
  std::function<void(const std::string&)> problem_;

  std::unique_ptr<ros::NodeHandle> nh_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Subscriber joint_sub_;
  ros::Publisher arm_pub_, head_pub_;
  std::atomic<bool> connected_{false};

  mutable std::mutex mutex_;
  std::condition_variable arrived_;
  long messages_ = 0, unstamped_ = 0, moves_ = 0;
  std::vector<std::pair<std::vector<std::string>, std::vector<int>>> layouts_;
  std::vector<std::string> heard_;            // every name the joint states carry
  std::vector<char> seen_;
  std::vector<double> latest_;
  std::deque<std::pair<double, Eigen::VectorXd>> states_;  // stamp, readings: the last kHistory s
  std::deque<double> ahead_;                  // stamp less arrival (s), the latest states
  double offset_ = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd target_;
  double sent_at_ = 0;                        // the latest state's stamp when the move was sent
};

}  // namespace

bool Available() { return true; }

std::unique_ptr<live::Robot> MakeRobot(const live::LiveOptions& options, const model::RigLayout& layout,
                                       std::string*) {
  return std::make_unique<RosRobot>(options, layout);
}

}  // namespace autocal::ros1
