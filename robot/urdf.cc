#include "robot/urdf.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

namespace autocal::robot {

namespace {

// urdfdom reports through console_bridge; a library of ours never prints, so
// its messages are caught and the first error becomes part of ours.
class Capture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FLOATING: return "floating";
    default: return "unknown";
  }
}

// The URDF parsed by urdfdom, its first complaint kept for the message.
urdf::ModelInterfaceSharedPtr ParseModel(const std::string& path, std::string* error) {
  static std::mutex mutex;  // console_bridge's handler is global
  std::lock_guard<std::mutex> lock(mutex);
  Capture capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string said = capture.first_error;
    if (!said.empty() && said.back() != '.') said += '.';
    *error = path + " is not a URDF autocal can read" + (said.empty() ? std::string(".") : ": " + said) +
             " Check it with check_urdf, or expand a xacro first.";
  }
  return model;
}

// A URDF is a tree: a link with two parents is refused, naming both joints
// (urdfdom keeps one of them, by the joints' names).
bool CheckTree(const urdf::ModelInterface& model, const std::string& path, std::string* error) {
  std::map<std::string, std::string> parent_joint_of;
  for (const auto& [name, joint] : model.joints_) {
    if (!joint) continue;
    const auto [at, inserted] = parent_joint_of.emplace(joint->child_link_name, name);
    if (!inserted) {
      *error = path + ": link '" + joint->child_link_name + "' is the child of two joints, '" + at->second + "' and '" +
               name + "'; a URDF is a tree, each link with one parent joint: remove one of them (a closed chain "
               "cannot be described in URDF).";
      return false;
    }
  }
  return true;
}

// The joints from the tip up to the base, tip first. A joint from a link
// back up its own chain makes a cycle, which the walk would follow for ever:
// refused, naming it.
bool WalkUp(const urdf::ModelInterface& model, const std::string& base, const std::string& tip,
            const std::string& path, std::vector<urdf::JointSharedPtr>* up, std::string* error) {
  std::set<std::string> seen;
  for (urdf::LinkConstSharedPtr link = model.getLink(tip); link->name != base;) {
    if (!seen.insert(link->name).second) {
      *error = path + ": the joints above link '" + tip + "' form a cycle through link '" + link->name +
               "' (joint '" + link->parent_joint->name + "' leads back to it); a URDF is a tree: remove the joint that "
               "closes the loop.";
      return false;
    }
    if (!link->parent_joint) {
      *error = path + ": link '" + tip + "' does not descend from '" + base + "' (the chain reaches the root '" +
               link->name + "'); --base must be an ancestor of --tip.";
      return false;
    }
    up->push_back(link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
    if (!link) {
      *error = path + ": joint '" + up->back()->name + "' names a parent link that does not exist.";
      return false;
    }
  }
  return true;
}

// One joint of the chain as autocal takes it: fixed, or revolute with a
// unit axis and its limits; anything else refused with the way out.
bool ReadJoint(const urdf::Joint& j, const std::string& path, UrdfJoint* joint, std::string* error) {
  UrdfJoint& out = *joint;
  out.name = j.name;
  out.parent_from_joint = ToIsometry(j.parent_to_joint_origin_transform);
  // Metres: an arm's joints lie within a kilometre of each other, and
  // lengths far beyond overflow the chain's D-H form (its squares).
  const Eigen::Vector3d xyz = out.parent_from_joint.translation();
  if (!out.parent_from_joint.matrix().allFinite() || xyz.cwiseAbs().maxCoeff() > 1e3) {
    std::ostringstream m;
    m << path << ": joint '" << j.name << "' has its origin at xyz " << xyz.x() << " " << xyz.y() << " " << xyz.z()
      << " m from its parent's; an arm's joint origins lie within 1000 m, in finite numbers (xyz and rpy).";
    *error = m.str();
    return false;
  }
  if (j.type == urdf::Joint::FIXED) {
    out.is_fixed = true;
  } else if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
    if (j.mimic) {
      *error = path + ": joint '" + j.name + "' mimics '" + j.mimic->joint_name +
               "'; autocal reads every joint of the chain on its own and cannot follow a mimic joint. "
               "Choose a --tip before it, or make it a fixed joint at its calibration pose.";
      return false;
    }
    out.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
    if (!(out.axis.norm() > 1e-9) || !out.axis.allFinite()) {
      *error = path + ": joint '" + j.name + "' has a zero axis (or one that is not a finite number).";
      return false;
    }
    out.axis.normalize();
    if (j.type == urdf::Joint::REVOLUTE && j.limits) {
      if (!std::isfinite(j.limits->lower) || !std::isfinite(j.limits->upper) || j.limits->lower > j.limits->upper) {
        std::ostringstream m;
        m << path << ": joint '" << j.name << "' has the limits lower " << j.limits->lower << " and upper "
          << j.limits->upper << " rad; lower must not exceed upper (swap them), and both must be numbers.";
        *error = m.str();
        return false;
      }
      out.limits = {j.limits->lower, j.limits->upper};
    }
  } else {
    *error = path + ": joint '" + j.name + "' is " + TypeName(j.type) +
             "; autocal calibrates revolute arms only (continuous, revolute and fixed joints). Choose a --base "
             "after it, or describe the joint as fixed at its calibration pose.";
    return false;
  }
  return true;
}

}  // namespace

int UrdfChain::NumMoving() const {
  return static_cast<int>(std::count_if(path.begin(), path.end(), [](const UrdfJoint& j) { return !j.is_fixed; }));
}

bool ReadUrdfChain(const std::string& path, const std::string& base, const std::string& tip,
                   const Eigen::Vector3d& tip_offset, UrdfChain* chain, std::string* error) {
  if (!std::filesystem::is_regular_file(path)) {
    *error = path + ": no such file; give the robot's URDF (xacro files must be expanded first: xacro in.xacro > out.urdf).";
    return false;
  }
  const urdf::ModelInterfaceSharedPtr model = ParseModel(path, error);
  if (!model) return false;
  // urdfdom links hold their children by shared_ptr: a URDF with a cycle
  // would keep its links alive for ever. Its graph is cut when we are done.
  struct CutGraph {
    const urdf::ModelInterfaceSharedPtr& model;
    ~CutGraph() {
      std::vector<urdf::LinkSharedPtr> links;
      model->getLinks(links);
      for (const urdf::LinkSharedPtr& l : links) l->child_links.clear(), l->child_joints.clear(), l->parent_joint.reset();
    }
  } cut{model};
  auto link_names = [&] {
    std::vector<urdf::LinkSharedPtr> links;
    model->getLinks(links);
    std::vector<std::string> names;
    for (const auto& l : links) names.push_back(l->name);
    std::sort(names.begin(), names.end());
    std::string s;
    for (size_t i = 0; i < names.size() && i < 12; ++i) s += (i ? ", " : "") + names[i];
    if (names.size() > 12) s += ", …";
    return s;
  };
  for (const std::string& name : {base, tip})
    if (!model->getLink(name)) {
      *error = path + " has no link '" + name + "'; its links are " + link_names() + ".";
      return false;
    }
  if (!CheckTree(*model, path, error)) return false;
  std::vector<urdf::JointSharedPtr> up;
  if (!WalkUp(*model, base, tip, path, &up, error)) return false;
  chain->robot = model->getName();
  chain->base = base;
  chain->tip = tip;
  chain->tip_offset = tip_offset;
  chain->path.clear();
  for (auto it = up.rbegin(); it != up.rend(); ++it) {
    UrdfJoint joint;
    if (!ReadJoint(**it, path, &joint, error)) return false;
    chain->path.push_back(joint);
  }
  if (chain->NumMoving() == 0) {
    *error = path + ": there is no moving joint between '" + base + "' and '" + tip + "'.";
    return false;
  }
  return true;
}

Eigen::Vector3d ComposeTip(const UrdfChain& chain, const Eigen::VectorXd& readings) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  int k = 0;
  for (const UrdfJoint& j : chain.path) {
    t = t * j.parent_from_joint;
    if (!j.is_fixed) t = t * Eigen::AngleAxisd(readings[k++], j.axis);
  }
  return t * chain.tip_offset;
}

ImportedArm ImportArm(const UrdfChain& chain, double parallel_tolerance) {
  // Each moving joint's axis at zero readings, and the tip, in the base frame.
  std::vector<model::AxisLine> axes;
  ImportedArm out;
  std::vector<std::string> names;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (const UrdfJoint& j : chain.path) {
    t = t * j.parent_from_joint;
    if (j.is_fixed) continue;
    axes.push_back({t.translation(), t.linear() * j.axis});
    out.limits.push_back(j.limits);
    names.push_back(j.name);
  }
  out.links = model::LinksFromAxes(axes, t * chain.tip_offset, parallel_tolerance);
  out.joint_names = names;
  const int n = static_cast<int>(axes.size());

  // The unit: the longest a of a jointed link other than the tip's.
  double longest = 0;
  for (int j = 1; j < n; ++j)
    if (std::abs(out.links[j].a) > longest) longest = std::abs(out.links[j].a), out.unit_link = j;

  for (int j = 0; j <= n; ++j) {
    const model::LinkValues& v = out.links[j];
    const bool dh = v.convention == model::Convention::kDH;
    std::vector<std::string> free;
    std::string comment;
    if (j == 0) {
      comment = "base link: " + chain.base + " → the axis of " + names[0];
    } else if (j < n) {
      comment = names[j - 1] + " (to the axis of " + names[j] + (dh ? ")" : ", parallel: Hayati)");
      free = dh ? std::vector<std::string>{"theta_off", "s", "a", "alpha"}
                : std::vector<std::string>{"theta_off", "a", "alpha", "beta"};
      if (j == 1) free.erase(std::remove_if(free.begin(), free.end(),
                                            [](const std::string& p) { return p == "theta_off" || p == "s"; }),
                             free.end());
      if (j == out.unit_link) {
        free.erase(std::remove(free.begin(), free.end(), "a"), free.end());
        comment += "; a fixed: sets the unit";
      }
    } else {
      comment = names[n - 1] + " (to the tracked point on " + chain.tip + ")";
      free = v.a > 1e-9 ? std::vector<std::string>{"theta_off", "s", "a"} : std::vector<std::string>{"s"};
    }
    out.free.push_back(free);
    out.comments.push_back(comment);
  }
  return out;
}

model::Rig ImportedArm::ToRig() const {
  model::RigLayout layout;
  for (const model::LinkValues& v : links) layout.arm.push_back(v.convention);
  layout.limits = limits;
  layout.limits.resize(layout.NumReadings(), {-model::RigLayout::kUnlimited, model::RigLayout::kUnlimited});
  layout.joint_names = joint_names;
  layout.joint_names.resize(layout.NumReadings());
  model::Rig rig(layout);
  for (size_t j = 0; j < links.size(); ++j) {
    const model::LinkValues& v = links[j];
    const std::pair<const char*, double> values[] = {
        {"theta_off", v.theta_off}, {"s", v.s}, {"a", v.a}, {"alpha", v.alpha}, {"beta", v.beta}};
    for (const auto& [name, value] : values) {
      const int i = rig.params.LinkIndex("arm", static_cast<int>(j), name);
      if (i >= 0) rig.params[i].value = std::round(value * 1e12) / 1e12;
    }
    for (const std::string& name : free[j]) rig.params[rig.params.LinkIndex("arm", static_cast<int>(j), name)].free = true;
  }
  return rig;
}

}  // namespace autocal::robot
