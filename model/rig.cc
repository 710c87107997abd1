#include "model/rig.h"

#include <cmath>

#include "base/check.h"

namespace autocal::model {

const Names<Convention>& ConventionNames() {
  static const Names<Convention> names{{Convention::kDH, "dh"}, {Convention::kHayati, "hayati"}};
  return names;
}

const std::vector<std::string>& LinkParameterNames(Convention c) {
  static const std::vector<std::string> dh{"theta_off", "s", "a", "alpha"};
  static const std::vector<std::string> hayati{"theta_off", "a", "alpha", "beta"};
  return c == Convention::kDH ? dh : hayati;
}

ParameterTable::ParameterTable(const RigLayout& layout) {
  AUTOCAL_CHECK(!layout.arm.empty(), "an arm has at least the base link A0");
  auto add_link = [this](const std::string& chain, int j, Convention c) {
    for (const std::string& p : LinkParameterNames(c)) {
      Parameter param;
      param.name = chain + "." + std::to_string(j) + "." + p;
      param.is_length = (p == "s" || p == "a");
      params_.push_back(param);
    }
  };
  for (int a = 0; a < layout.NumArms(); ++a)
    for (int j = 0; j <= layout.ArmJoints(a); ++j) add_link(layout.ArmPrefix(a), j, layout.ArmLinks(a)[j]);
  for (int j = 0; j < 4; ++j) add_link("head", j, layout.head[j]);
  for (int c = 0; c < 2; ++c) {
    const std::string cam = c == 0 ? "left" : "right";
    const std::vector<std::string>& names = CameraParameterNames(layout.CameraOf(cam).model);
    camera_first_[c] = size();
    camera_count_[c] = static_cast<int>(names.size());
    for (const std::string& p : names) {
      Parameter param;
      param.name = cam + "." + p;
      if (p == "aspect") param.value = 1.0;
      params_.push_back(param);
    }
  }
  for (int k = 1; k < layout.NumPoints(); ++k) add_link("point", k, Convention::kDH);
  if (layout.timed)
    for (const std::string& name : ClockParameterNames()) params_.push_back({name, 0.0, false, false});
  if (layout.tip_shift)
    for (const std::string& name : TipShiftParameterNames()) params_.push_back({name, 0.0, false, false});
  for (int i = 0; i < size(); ++i) index_[params_[i].name] = i;
}

int RigLayout::FindArm(const std::string& name) const {
  for (int a = 0; a < NumArms(); ++a)
    if (ArmName(a) == name) return a;
  return -1;
}

std::pair<double, double> RigLayout::ArmLimit(int a, int joint) const {
  if (a == 0) return Limit(joint);
  const auto& limits = more_arms[a - 1].limits;
  if (joint >= 0 && joint < static_cast<int>(limits.size())) return limits[joint];
  return {-kUnlimited, kUnlimited};
}

int ParameterTable::Find(const std::string& name) const {
  auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

int ParameterTable::LinkIndex(const std::string& chain, int link, const std::string& param) const {
  return Find(chain + "." + std::to_string(link) + "." + param);
}

int ParameterTable::CameraIndex(const std::string& camera, int p) const {
  AUTOCAL_CHECK(camera == "left" || camera == "right", "no camera named " << camera);
  const int c = camera == "left" ? 0 : 1;
  AUTOCAL_CHECK(p >= 0 && p < camera_count_[c], "intrinsic " << p << " of a camera with " << camera_count_[c]);
  return camera_first_[c] + p;
}

bool ParameterTable::IsIntrinsic(int i) const {
  for (int c = 0; c < 2; ++c)
    if (i >= camera_first_[c] && i < camera_first_[c] + camera_count_[c]) return true;
  return false;
}

Eigen::VectorXd ParameterTable::Values() const {
  Eigen::VectorXd v(size());
  for (int i = 0; i < size(); ++i) v[i] = params_[i].value;
  return v;
}

void ParameterTable::SetValues(const Eigen::VectorXd& values) {
  AUTOCAL_CHECK(values.size() == size(), "value vector of size " << values.size());
  for (int i = 0; i < size(); ++i) params_[i].value = values[i];
}

std::vector<int> ParameterTable::FreeIndices() const {
  std::vector<int> free;
  for (int i = 0; i < size(); ++i)
    if (params_[i].free) free.push_back(i);
  return free;
}

int ParameterTable::NumFree() const { return static_cast<int>(FreeIndices().size()); }

Rig WithLayout(const Rig& rig, RigLayout layout) {
  Rig out(std::move(layout));
  for (const Parameter& p : rig.params.all()) {
    const int i = out.params.Find(p.name);
    if (i >= 0) out.params[i] = p;
  }
  return out;
}

const std::vector<std::string>& ClockParameterNames() {
  static const std::vector<std::string> names = {"left.time_offset", "right.time_offset", "left.time_drift",
                                                 "right.time_drift"};
  return names;
}

const std::vector<std::string>& TipShiftParameterNames() {
  static const std::vector<std::string> names = {"left.tip_shift", "right.tip_shift"};
  return names;
}

Rig WithTipShift(const Rig& rig) {
  if (rig.layout.tip_shift) return rig;
  RigLayout layout = rig.layout;
  layout.tip_shift = true;
  Rig out = WithLayout(rig, layout);
  for (const std::string& name : TipShiftParameterNames()) out.params[out.params.Find(name)].free = true;
  return out;
}

Rig WithTimeOffsets(const Rig& rig, double offset, bool free) {
  RigLayout layout = rig.layout;
  layout.timed = true;
  Rig out = rig.layout.timed ? rig : WithLayout(rig, layout);
  for (const ClockParam name : {kLeftTimeOffset, kRightTimeOffset}) {
    Parameter& p = out.params[out.params.Find(ClockParameterName(name))];
    p.value = offset;
    p.free = free;
  }
  return out;
}

const char* ImageUnit(const RigLayout& layout) {
  return layout.left.width > 0 && layout.right.width > 0 ? "px" : "image units";
}

std::string CameraParameterName(const std::string& camera, CameraParam p) {
  AUTOCAL_CHECK(p <= kVOff, "intrinsic " << p << " is its model's own; name it by CameraParameterNames");
  return camera + "." + Camera::ParameterNames()[p];
}

Eigen::VectorXd CameraIntrinsics(const Rig& rig, const std::string& camera) {
  const int first = rig.params.CameraIndex(camera, kF);
  Eigen::VectorXd k(NumCameraParameters(rig.layout.CameraOf(camera).model));
  for (int i = 0; i < k.size(); ++i) k[i] = rig.params[first + i].value;
  return k;
}

std::vector<std::string> LensParameterNames(const RigLayout& layout, const std::string& camera) {
  const std::vector<std::string>& names = CameraParameterNames(layout.CameraOf(camera).model);
  std::vector<std::string> out;
  for (size_t i = kK1; i < names.size(); ++i) out.push_back(camera + "." + names[i]);
  return out;
}

namespace {

// Whether a parameter is an angle (its value wraps): a link's theta_off,
// alpha, beta; not a camera's alpha (the double sphere's).
bool IsAngle(const std::string& name) {
  if (name.rfind("left.", 0) == 0 || name.rfind("right.", 0) == 0) return false;
  const std::string last = name.substr(name.rfind('.') + 1);
  return last == "theta_off" || last == "alpha" || last == "beta";
}

}  // namespace

std::string ParameterUnit(const std::string& name, const std::string& length_unit, const RigLayout& layout) {
  const std::string last = name.substr(name.rfind('.') + 1);
  if (IsAngle(name)) return "rad";
  if (last == "s" || last == "a") return length_unit;
  if (last == "f" || last == "u_off" || last == "v_off" || last == "tip_shift") return ImageUnit(layout);
  if (last == "time_offset") return "s";
  if (last == "time_drift") return "s/s";
  return "1";  // aspect and the distortion coefficients
}

double ParameterDifference(const std::string& name, double a, double b) {
  const double d = a - b;
  return IsAngle(name) ? std::remainder(d, 2 * RigLayout::kPi) : d;
}

std::vector<std::string> ForbiddenFree(const Rig& rig) {
  std::vector<std::string> names;
  auto check = [&](const std::string& name) {
    const int i = rig.params.Find(name);
    if (i >= 0 && rig.params[i].free) names.push_back(name);
  };
  check("head.3.a");
  check("head.3.alpha");
  if (rig.layout.fixed_cameras) {
    check("head.1.a");
    check("head.1.alpha");
  }
  for (int k = 1; k < rig.layout.NumPoints(); ++k) check("point." + std::to_string(k) + ".alpha");
  for (const char* camera : {"left", "right"})
    if ((std::string(camera) == "left" ? rig.layout.left : rig.layout.right).dimensions == 1) {
      check(CameraParameterName(camera, kAspect));
      check(CameraParameterName(camera, kVOff));
    }
  return names;
}

}  // namespace autocal::model
