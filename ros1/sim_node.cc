// The simulated robot as a ROS robot (ros1.h, ServeSimRobot).
#include <algorithm>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "ros1/node.h"
#include "ros1/ros1.h"
#include "tracker/bag_source.h"

namespace autocal::ros1 {
namespace {

class SimNodeImpl final : public SimNode {
 public:
  SimNodeImpl(robot::SimRobot& robot, const model::RigLayout& layout, const SimServeOptions& o)
      : robot_(robot), o_(o), names_(tracker::JointStateNames(layout, o.topics.joints)),
        nj_(layout.NumJoints()) {}

  bool Start(std::string* error) {
    if (!StartNode("autocal_sim_robot", 10, error)) return false;
    nh_ = std::make_unique<ros::NodeHandle>();
    states_ = nh_->advertise<sensor_msgs::JointState>(o_.topics.joint_states, 200);
    const std::string* topics[2] = {&o_.topics.left_image, &o_.topics.right_image};
    for (int cam = 0; cam < 2; ++cam)
      images_[cam] = o_.raw_images ? nh_->advertise<sensor_msgs::Image>(*topics[cam], 30)
                                   : nh_->advertise<sensor_msgs::CompressedImage>(*topics[cam] + "/compressed", 30);
    commands_.push_back(nh_->subscribe(o_.topics.command, 10, &SimNodeImpl::OnCommand, this));
    if (!o_.topics.head_command.empty() && o_.topics.head_command != o_.topics.command)
      commands_.push_back(nh_->subscribe(o_.topics.head_command, 10, &SimNodeImpl::OnCommand, this));
    robot_.OnFrame([this](int cam, double t, const std::vector<unsigned char>& jpeg) { Publish(cam, t, jpeg); });
    if (!robot_.StartUnserved(error)) return false;
    spinner_ = std::make_unique<ros::AsyncSpinner>(1);
    spinner_->start();
    states_thread_ = std::thread([this] {
      robot_.StreamStates([this](const robot::State& s) {
        if (!ros::ok()) return false;
        sensor_msgs::JointState m;
        m.header.stamp = ros::Time(s.t);
        m.name = names_;
        m.position = s.joints;
        m.position.insert(m.position.end(), s.cameras.begin(), s.cameras.end());
        {
          std::lock_guard<std::mutex> lock(mutex_);
          if (target_.empty()) target_ = m.position;  // where the arm rests
        }
        states_.publish(m);
        return true;
      });
    });
    return true;
  }

  ~SimNodeImpl() override {
    robot_.Stop();  // ends the state stream and the renders
    if (states_thread_.joinable()) states_thread_.join();
    if (spinner_) spinner_->stop();
    for (ros::Subscriber& s : commands_) s.shutdown();
  }

 private:
  void Publish(int cam, double t, const std::vector<unsigned char>& jpeg) {
    const ros::Time stamp(t + o_.stamp_delay);
    const std::string frame = cam == 0 ? "left_optical" : "right_optical";
    if (!o_.raw_images) {
      sensor_msgs::CompressedImage m;
      m.header.stamp = stamp, m.header.frame_id = frame;
      m.format = "jpeg";
      m.data = jpeg;
      images_[cam].publish(m);
      return;
    }
    const cv::Mat image = cv::imdecode(jpeg, cv::IMREAD_UNCHANGED);
    sensor_msgs::Image m;
    m.header.stamp = stamp, m.header.frame_id = frame;
    m.height = image.rows, m.width = image.cols;
    m.encoding = image.channels() == 1 ? "mono8" : "bgr8";
    m.step = static_cast<uint32_t>(image.cols * image.channels());
    m.data.resize(static_cast<size_t>(m.step) * image.rows);
    for (int y = 0; y < image.rows; ++y) std::copy_n(image.ptr<uint8_t>(y), m.step, m.data.data() + y * m.step);
    images_[cam].publish(m);
  }

  // A trajectory's last point is the move's target; the readings it does
  // not name keep theirs (an arm's and a head's controllers each name their own).
  void OnCommand(const trajectory_msgs::JointTrajectoryConstPtr& m) {
    if (m->points.empty()) return;
    const trajectory_msgs::JointTrajectoryPoint& last = m->points.back();
    std::vector<double> target;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (target_.empty()) return;  // no state out yet
      for (size_t i = 0; i < m->joint_names.size(); ++i) {
        const auto it = std::find(names_.begin(), names_.end(), m->joint_names[i]);
        if (it == names_.end() || i >= last.positions.size()) {
          ROS_WARN("autocal sim-robot: a trajectory names %s, which this robot does not have; ignored",
                   m->joint_names[i].c_str());
          return;
        }
        target_[static_cast<size_t>(it - names_.begin())] = last.positions[i];
      }
      target = target_;
    }
    std::string refusal;
    if (!robot_.Move(std::vector<double>(target.begin(), target.begin() + nj_),
                     std::vector<double>(target.begin() + nj_, target.end()), &refusal))
      ROS_WARN("autocal sim-robot: move refused: %s", refusal.c_str());
  }

  robot::SimRobot& robot_;
  const SimServeOptions o_;
  const std::vector<std::string> names_;
  const int nj_;
  std::unique_ptr<ros::NodeHandle> nh_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  ros::Publisher states_, images_[2];
  std::vector<ros::Subscriber> commands_;
  std::thread states_thread_;
  std::mutex mutex_;
  std::vector<double> target_;  // the readings' latest targets
};

}  // namespace

std::unique_ptr<SimNode> ServeSimRobot(robot::SimRobot& robot, const model::RigLayout& layout,
                                       const SimServeOptions& options, std::string* error) {
  auto node = std::make_unique<SimNodeImpl>(robot, layout, options);
  if (!node->Start(error)) return nullptr;
  return node;
}

}  // namespace autocal::ros1
