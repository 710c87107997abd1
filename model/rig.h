// The rig: which links the arm and the head have, which convention each uses,
// the cameras' dimensions, and the named parameter table with free/fixed flags.
//
// Conventions (docs/ARCHITECTURE.md §3, paper §2):
//   D-H link    A = Rot(z,θ) Trans(z,s) Trans(x,a) Rot(x,α)        (eq. before (1))
//   Hayati link A = Rot(z,θ) Trans(x,a) Rot(x,α) Rot(y,β)
// with θ = reading + theta_off for jointed links and θ = theta_off otherwise.
// Arm: arm.0 is the constant base link A0, arm.1..arm.N follow joints 1..N; the
// tracked point P is the origin of the last frame (eq. 2). Head: right camera
// →Ã0→ frame 0 →Ã1(θ_R)→ frame 1 = arm base →Ã2(θ_L)→ frame 2 →Ã3→ left camera
// (eqs. 5–6); head.3.a and head.3.alpha are redundant and always fixed at 0.
#pragma once

#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "base/names.h"
#include "model/camera.h"

namespace autocal::model {

enum class Convention { kDH, kHayati };

const Names<Convention>& ConventionNames();  // "dh", "hayati"

// The parameter names a link of a convention has, in table order.
const std::vector<std::string>& LinkParameterNames(Convention c);

struct Parameter {
  std::string name;   // e.g. "arm.1.theta_off"
  double value = 0.0; // radians or the config's length unit; pixels for intrinsics
  bool free = false;
  bool is_length = false;  // s, a, or a head/arm length: scales with the rig
  // A Gaussian prior about prior_mean (the nominal value the config gave)
  // with std prior_sigma (in the value's unit): the datasheet's tolerance.
  // 0: none. Only a free parameter has one (solver/prior.h).
  double prior_sigma = 0.0;
  double prior_mean = 0.0;
  bool HasPrior() const { return prior_sigma > 0.0; }
};

// What a camera measures: 1 (u only) or 2 (u, v) coordinates, and its image
// size in pixels (0 when unknown; needed for exports and in-view tests).
// Its model (model/camera.h) names its intrinsics in the parameter table.
struct CameraLayout {
  int dimensions = 2;
  int width = 0, height = 0;
  CameraModel model = CameraModel::kPinholeOpenCv;
  // A fisheye lens images a disc: its radius (px) about the image's centre,
  // outside of which the image is black (0: the lens fills the image).
  double image_circle = 0;

  bool InImage(double u, double v, double margin = 0.0) const {
    if (width <= 0) return true;
    if (u < margin || u > width - margin) return false;
    if (dimensions == 1 || height <= 0) return true;
    if (!(v >= margin && v <= height - margin)) return false;
    const double du = u - 0.5 * width, dv = v - 0.5 * height, r = image_circle - margin;
    return image_circle <= 0 || du * du + dv * dv <= r * r;
  }
};

// An arm beyond the first (rig.arms): a chain of its own from the base
// frame, links A0 … AN named arm.<name>.<j>.*, its joints read from the same
// slots joint_1 … as the first arm's. A sample is of one arm: the target
// it saw (Sample::point, RigLayout::NumTargets) says which.
struct ArmLayout {
  std::string name;
  std::vector<Convention> links;                  // A0 .. AN
  std::vector<std::pair<double, double>> limits;  // per joint (rad), as RigLayout::limits
  std::vector<std::string> joint_names;           // per joint, as RigLayout::joint_names
};

// The topology of a rig: everything except the parameter values.
struct RigLayout {
  std::vector<Convention> arm;                  // the first arm: arm.0 (A0) .. arm.N
  std::array<Convention, 4> head{Convention::kDH, Convention::kDH, Convention::kDH,
                                 Convention::kDH};
  CameraLayout left, right;
  // Range of each reading (joint_1..joint_N, cam_right, cam_left), rad: the
  // rig's `limits`. A reading without one is unlimited (±∞); a planner draws
  // such a joint over [−π, π].
  std::vector<std::pair<double, double>> limits;
  // The robot's own name of each reading's joint (rig.arm[j].joint: an
  // imported URDF's, what its /joint_states calls it); "" or missing: the
  // reading's name (joint_1 … joint_N, cam_right, cam_left).
  std::vector<std::string> joint_names;
  // Cameras without axes (eye-to-hand: on a tripod, on the robot's base),
  // given by their poses (model/camera_pose.h): cam_right and cam_left are
  // always 0, the head links are D-H, and head.1.a, head.1.alpha are fixed 0
  // like head.3's, which leaves exactly six pose parameters per camera.
  bool fixed_cameras = false;
  // Markers besides the tip (rig.points): point 0 is the origin of the last
  // frame (arm.N, eq. 2); point k ≥ 1 is the origin of its own last link,
  // point.k = DH(θ_N + θ_off, s, a, 0) after arm.N−1, like arm.N but with its
  // own offset. These are the names of points 1, 2, … (a sample's `point`).
  std::vector<std::string> points;
  // Samples timed against a joint log (solver.time_offset): each
  // camera's clock offset to the log is a parameter, left.time_offset and
  // right.time_offset (s), and its drift rate, left.time_drift and
  // right.time_drift (s/s, fixed at 0 unless solver.time_offset.drift), with
  //   t_log = t_frame + offset + drift · (t_frame + offset − t_0),
  // t_0 the log's first row: the drift gained over the log's own time since
  // it began, so that the offset is the one at the log's start whatever epoch
  // either clock counts from. A sample with a log then takes its readings
  // from the log at that time (model/loop.h).
  bool timed = false;
  // The tip is a ball of this radius (m, rig.tip_radius; 0: a point): its
  // image's centroid is predicted, not its centre's projection
  // (model/camera.h, ProjectBall).
  double tip_radius = 0;
  // The tips' image positions shifted along the pointer (solver.tip_shift):
  // each camera's shift a parameter, left.tip_shift and right.tip_shift (in
  // the image unit, + toward the wrist), added to the tip's projection along
  // the image of the last link, from its joint's axis to the tip
  // (model/loop.h). A soft lens and a compressed image leave the tracked
  // tips so shifted, the same way at every configuration, which the
  // pointer's length would otherwise absorb.
  bool tip_shift = false;

  // Several arms sharing the base and the cameras (rig.arms): the first
  // arm's name (its links are then arm.<name>.<j>; "" for rig.arm, whose
  // links are arm.<j>), and the others. point_arm: per point, the arm it is
  // on (0 the first, a the more_arms[a − 1]); empty: all on the first.
  std::string arm_name;
  std::vector<ArmLayout> more_arms;
  std::vector<int> point_arm;

  // A camera's layout by name: "left" or "right".
  const CameraLayout& CameraOf(const std::string& camera) const { return camera == "left" ? left : right; }

  int NumPoints() const { return 1 + static_cast<int>(points.size()); }
  int NumArms() const { return 1 + static_cast<int>(more_arms.size()); }
  const std::vector<Convention>& ArmLinks(int a) const { return a == 0 ? arm : more_arms[a - 1].links; }
  int ArmJoints(int a) const { return static_cast<int>(ArmLinks(a).size()) - 1; }
  const std::string& ArmName(int a) const { return a == 0 ? arm_name : more_arms[a - 1].name; }
  // The prefix of arm a's link parameters: "arm" or "arm.<name>".
  std::string ArmPrefix(int a) const { return ArmName(a).empty() ? "arm" : "arm." + ArmName(a); }
  // The arm (by name) or −1.
  int FindArm(const std::string& name) const;
  // What a sample sees (Sample::point): 0 the first arm's tip, 1 … P the
  // points (rig.points), P + a the tip of arm a ≥ 1.
  int NumTargets() const { return NumPoints() + static_cast<int>(more_arms.size()); }
  int ArmTip(int a) const { return a == 0 ? 0 : NumPoints() + a - 1; }
  int TargetArm(int target) const {
    if (target == 0) return 0;
    if (target < NumPoints()) return point_arm.empty() ? 0 : point_arm[target - 1];
    return target - NumPoints() + 1;
  }
  // Arm a's joint limit (0-based joint), ±∞ without one.
  std::pair<double, double> ArmLimit(int a, int joint) const;
  // Arm a's robot name for its joint (0-based), "" without one (joint_names).
  std::string ArmJointName(int a, int joint) const {
    const std::vector<std::string>& names = a == 0 ? joint_names : more_arms[a - 1].joint_names;
    return joint >= 0 && joint < static_cast<int>(names.size()) ? names[joint] : "";
  }
  // The robot's name for a reading (0-based: joints, then cam_right, cam_left), "" without one.
  std::string JointName(int reading) const {
    return reading >= 0 && reading < static_cast<int>(joint_names.size()) ? joint_names[reading] : "";
  }

  // The reading slots for joints: the most any arm has.
  int NumJoints() const {
    int n = static_cast<int>(arm.size()) - 1;
    for (const ArmLayout& m : more_arms) n = std::max(n, static_cast<int>(m.links.size()) - 1);
    return n;
  }
  // Readings per sample: joint_1..joint_N, cam_right, cam_left.
  int NumReadings() const { return NumJoints() + 2; }
  // Their names in sample order (the CSV columns, the joint log's after t).
  std::vector<std::string> ReadingNames() const {
    std::vector<std::string> names;
    for (int j = 1; j <= NumJoints(); ++j) names.push_back("joint_" + std::to_string(j));
    names.push_back("cam_right");
    names.push_back("cam_left");
    return names;
  }
  std::pair<double, double> Limit(int reading) const {
    if (reading >= 0 && reading < static_cast<int>(limits.size())) return limits[reading];
    return {-kUnlimited, kUnlimited};
  }
  static constexpr double kUnlimited = std::numeric_limits<double>::infinity();
  static constexpr double kPi = 3.14159265358979323846;
};

// The named parameter table of a layout. Order: arm.0..arm.N, head.0..head.3
// (each with its convention's names), then left.*, right.*, then point.1.*,
// point.2.* … (D-H names) for the layout's extra points, then, for a timed
// layout, the clock parameters (ClockParameterNames), then, with tip_shift,
// left.tip_shift and right.tip_shift (TipShiftParameterNames).
class ParameterTable {
 public:
  ParameterTable() = default;
  explicit ParameterTable(const RigLayout& layout);

  int size() const { return static_cast<int>(params_.size()); }
  const Parameter& operator[](int i) const { return params_[i]; }
  Parameter& operator[](int i) { return params_[i]; }
  const std::vector<Parameter>& all() const { return params_; }

  // Index of a name, or -1.
  int Find(const std::string& name) const;
  // Index of a link parameter ("arm", 2, "a"), or -1 when the link lacks it.
  int LinkIndex(const std::string& chain, int link, const std::string& param) const;
  // Index of a camera's intrinsic: p one of kF … kVOff, which every model
  // begins with, or the index within its model's (CameraIndex(c, kF) + p).
  int CameraIndex(const std::string& camera, int p) const;
  // Whether entry i is one of a camera's intrinsics.
  bool IsIntrinsic(int i) const;

  Eigen::VectorXd Values() const;
  void SetValues(const Eigen::VectorXd& values);
  std::vector<int> FreeIndices() const;
  int NumFree() const;

 private:
  std::vector<Parameter> params_;
  std::unordered_map<std::string, int> index_;
  int camera_first_[2] = {-1, -1};    // left, right: their intrinsics' first index
  int camera_count_[2] = {0, 0};      // and how many their model has
};

// A rig: layout plus its parameter table.
struct Rig {
  RigLayout layout;
  ParameterTable params;

  Rig() = default;
  explicit Rig(RigLayout l) : layout(std::move(l)), params(layout) {}
};

// The rig on another layout (more points, timed), its parameters copied by
// name: those the new layout lacks are dropped, new ones keep their defaults.
Rig WithLayout(const Rig& rig, RigLayout layout);

// A timed layout's clock parameters, in the table's order: left.time_offset,
// right.time_offset, left.time_drift, right.time_drift (ClockParam indexes them).
enum ClockParam { kLeftTimeOffset = 0, kRightTimeOffset, kLeftTimeDrift, kRightTimeDrift };
const std::vector<std::string>& ClockParameterNames();
inline const std::string& ClockParameterName(ClockParam p) { return ClockParameterNames()[p]; }

// left.tip_shift, right.tip_shift: a layout's with tip_shift.
const std::vector<std::string>& TipShiftParameterNames();

// The rig with the tip shifts (RigLayout::tip_shift), both free and started
// at 0 when it lacked them; as it is when it has them.
Rig WithTipShift(const Rig& rig);

// The rig made timed (if it is not) with both cameras' clock offsets,
// left.time_offset and right.time_offset, set to `offset` (s) and freed or
// fixed.
Rig WithTimeOffsets(const Rig& rig, double offset, bool free);

// The unit of image coordinates: "px" when both cameras have a pixel size
// (width), else "image units" (the paper's one-dimensional cameras measure in
// the image plane's own unit). The one place that names it.
const char* ImageUnit(const RigLayout& layout);

// A camera's intrinsic's name in the table: "left.f" for ("left", kF); p
// one of kF … kVOff, which every model shares.
std::string CameraParameterName(const std::string& camera, CameraParam p);

// A camera's intrinsics, in its model's order (model/camera.h): "left" or
// "right".
Eigen::VectorXd CameraIntrinsics(const Rig& rig, const std::string& camera);
// Its model's lens coefficients' names in the table ("left.k1" … ), those
// after f aspect u_off v_off.
std::vector<std::string> LensParameterNames(const RigLayout& layout, const std::string& camera);

// The unit a parameter's value is in, by its name: "rad" for angles,
// `length_unit` for lengths, the image unit for f, u_off, v_off and
// tip_shift, "s" and "s/s" for the clocks, "1" for aspect and the
// distortion coefficients.
std::string ParameterUnit(const std::string& name, const std::string& length_unit, const RigLayout& layout);

// a − b of a parameter's values: for an angle (theta_off, alpha, beta)
// wrapped into [−π, π], θ and θ + 2π being the same link.
double ParameterDifference(const std::string& name, double a, double b);

// Parameters that the conventions make redundant and that must stay fixed
// (head.3.a, head.3.alpha; head.1.a, head.1.alpha of fixed cameras; point.k.alpha;
// aspect and v_off of one-dimensional cameras).
// Returns the names among the free ones, empty when the free set is allowed.
std::vector<std::string> ForbiddenFree(const Rig& rig);

}  // namespace autocal::model
