// The arm as a physical body: capsules along its links and the pointer, and
// the tip as a small ball. The renderer draws it (sim/render.h); the renderer's
// ground truth and the planner (plan/) test with it whether a link hides the
// tip from a camera.
//
// The capsules follow the kinematic structure: for each joint a segment along
// its axis (the D-H offset s) and one along the common normal (a), from joint
// 1's frame on; A0 only places the robot relative to the head and carries a
// pedestal below the base. The last segment is the pointer that carries the tip.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "model/rig.h"

namespace autocal::model {

struct Capsule {
  Eigen::Vector3d a, b;  // segment end points, base frame
  double radius;
  float albedo;          // 0..1, for drawing
  bool pointer = false;  // the pointer carrying the tip: it may cross the tip's disc
};

struct BodyOptions {
  double link_radius = 0.035;     // m (the config's length unit)
  double pointer_radius = 0.002;  // m
  double tip_radius = 0.008;      // m
};

struct ArmBody {
  std::vector<Capsule> capsules;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  // base frame
  double tip_radius = 0.008;
};

// Arm `arm`'s body (0 the first; rig.arms) at the readings.
ArmBody ArmBodyAt(const Rig& rig, const Eigen::VectorXd& readings, const BodyOptions& options, int arm = 0);

// Ray–capsule and ray–sphere intersections: the distance along the unit ray
// from o in direction d, +∞ when missed; `normal` receives the outward normal.
float HitCapsule(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& a,
                 const Eigen::Vector3f& b, float r, Eigen::Vector3f* normal);
float HitSphere(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& c, float r);

// A ball that may hide the tip too (a distractor in a simulated scene).
struct Ball {
  Eigen::Vector3d centre;
  double radius;
};

// Whether the tip is hidden, wholly or in part (its centre or a point near its
// rim), from a camera whose focal point is `eye` (base frame), by a link or a
// ball nearer to the camera. The pointer does not count: it touches the tip
// from some side in every view, and coping with it is the tracker's job.
bool TipHidden(const ArmBody& body, const Eigen::Vector3d& eye, const std::vector<Ball>& balls = {});

// The first link (not the pointer) the tip's ball reaches into, or −1: the
// arm runs its tip into itself there, a configuration no robot can take (and
// one whose tip a link would cut in every view).
int TipInsideLink(const ArmBody& body);

// Whether the pointer lies between the camera and the middle of the tip's
// disc (any point within `fraction` of its radius from the centre): then it
// crosses the tip in the image and biases where its centre is found, which the
// tip's own outline cannot show. A pointer seen from the side, or behind the
// tip, only touches the rim.
bool PointerCoversTip(const ArmBody& body, const Eigen::Vector3d& eye, double fraction = 0.5);

}  // namespace autocal::model
