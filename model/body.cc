#include "model/body.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "model/chain.h"

namespace autocal::model {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

double Value(const Rig& rig, const std::string& name) {
  const int i = rig.params.Find(name);
  return i < 0 ? 0.0 : rig.params[i].value;
}

}  // namespace

ArmBody ArmBodyAt(const Rig& rig, const Eigen::VectorXd& readings, const BodyOptions& o, int arm) {
  ArmBody body;
  const int n = rig.layout.ArmJoints(arm);
  const std::vector<Convention>& links = rig.layout.ArmLinks(arm);
  const std::string chain = rig.layout.ArmPrefix(arm) + ".";
  std::vector<Eigen::Vector3d> origins;
  const std::string p0 = chain + "0.";
  Eigen::Matrix4d T = LinkMatrix(links[0], Value(rig, p0 + "theta_off"), Value(rig, p0 + "s"),
                                 Value(rig, p0 + "a"), Value(rig, p0 + "alpha"), Value(rig, p0 + "beta"));
  const Eigen::Vector3d base = T.block<3, 1>(0, 3);
  body.capsules.push_back({base - 0.8 * T.block<3, 1>(0, 2), base, 1.6 * o.link_radius, 0.45f});
  for (int j = 1; j <= n; ++j) {
    const std::string p = chain + std::to_string(j) + ".";
    const Convention c = links[j];
    const double theta = Value(rig, p + "theta_off") + readings[j - 1];
    // Each link's own offset along z (s) and along x (a) as separate segments.
    const Eigen::Matrix4d elbow =
        T * LinkMatrix(Convention::kDH, theta, c == Convention::kDH ? Value(rig, p + "s") : 0.0, 0.0, 0.0, 0.0);
    origins.push_back(T.block<3, 1>(0, 3));
    origins.push_back(elbow.block<3, 1>(0, 3));
    T = T * LinkMatrix(c, theta, Value(rig, p + "s"), Value(rig, p + "a"), Value(rig, p + "alpha"),
                       Value(rig, p + "beta"));
  }
  origins.push_back(T.block<3, 1>(0, 3));
  body.tip = origins.back();
  // Drop repeated points; the last segment carries the pointer.
  std::vector<Eigen::Vector3d> pts;
  for (const auto& p : origins)
    if (pts.empty() || (p - pts.back()).norm() > 1e-3) pts.push_back(p);
  for (size_t i = 1; i < pts.size(); ++i) {
    const bool pointer = i + 1 == pts.size();
    body.capsules.push_back({pts[i - 1], pts[i], pointer ? o.pointer_radius : o.link_radius * (1.0 - 0.08 * i),
                             pointer ? 0.35f : (i % 2 ? 0.75f : 0.55f), pointer});
  }
  body.tip_radius = o.tip_radius;
  return body;
}

float HitCapsule(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& a,
                 const Eigen::Vector3f& b, float r, Eigen::Vector3f* normal) {
  const Eigen::Vector3f ba = b - a, oa = o - a;
  const float baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  float best = kInf;
  if (baba > 0) {
    const float A = baba - bard * bard, B = baba * rdoa - baoa * bard, C = baba * oaoa - baoa * baoa - r * r * baba;
    const float h = B * B - A * C;
    if (A > 1e-12f && h >= 0) {
      const float t = (-B - std::sqrt(h)) / A;
      const float y = baoa + t * bard;
      if (t > 0 && y > 0 && y < baba) {
        *normal = (oa + t * d - ba * (y / baba)) / r;
        return t;
      }
    }
  }
  // End caps: spheres at a and b.
  for (const Eigen::Vector3f* c : {&a, &b}) {
    const Eigen::Vector3f oc = o - *c;
    const float bq = oc.dot(d), cq = oc.dot(oc) - r * r, h = bq * bq - cq;
    if (h < 0) continue;
    const float t = -bq - std::sqrt(h);
    if (t > 0 && t < best) {
      best = t;
      *normal = (oc + t * d) / r;
    }
  }
  return best;
}

float HitSphere(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& c, float r) {
  const Eigen::Vector3f oc = o - c;
  const float b = oc.dot(d), q = oc.dot(oc) - r * r, h = b * b - q;
  if (h < 0) return kInf;
  const float t = -b - std::sqrt(h);
  return t > 0 ? t : kInf;
}

// Whether `covered(o, d, front, distance)` holds for one of the rays from the
// eye to the tip's centre and to eight points at `fraction` of its radius
// around it, on the disc the eye sees; `front` is where the ray meets the
// tip's sphere (∞ when it misses), `distance` how far the aimed point is.
template <typename Covered>
bool AnyRayToTheDisc(const ArmBody& body, const Eigen::Vector3d& eye, double fraction, const Covered& covered) {
  const Eigen::Vector3d axis = (body.tip - eye).normalized();
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  const Eigen::Vector3f o = eye.cast<float>();
  for (int k = -1; k < 8; ++k) {
    const Eigen::Vector3d target =
        k < 0 ? body.tip
              : body.tip + fraction * body.tip_radius * (std::cos(k * M_PI / 4) * e1 + std::sin(k * M_PI / 4) * e2);
    const Eigen::Vector3d ray = target - eye;
    const Eigen::Vector3f d = (ray / ray.norm()).cast<float>();
    const float front = HitSphere(o, d, body.tip.cast<float>(), static_cast<float>(body.tip_radius));
    if (covered(o, d, front, static_cast<float>(ray.norm()))) return true;
  }
  return false;
}

bool TipHidden(const ArmBody& body, const Eigen::Vector3d& eye, const std::vector<Ball>& balls) {
  // Hidden when any nearer surface covers the centre or one of eight points
  // near the rim of the tip's disc: a partly hidden tip has a biased centroid,
  // so it counts as hidden. The sphere's own front surface along a ray is
  // where the tip is seen.
  return AnyRayToTheDisc(body, eye, 0.9, [&](const Eigen::Vector3f& o, const Eigen::Vector3f& d, float front,
                                             float distance) {
    const float limit = std::isfinite(front) ? front : distance;
    Eigen::Vector3f n;
    for (const Capsule& cap : body.capsules)
      if (!cap.pointer &&
          HitCapsule(o, d, cap.a.cast<float>(), cap.b.cast<float>(), static_cast<float>(cap.radius), &n) < limit)
        return true;
    for (const Ball& b : balls)
      if (HitSphere(o, d, b.centre.cast<float>(), static_cast<float>(b.radius)) < limit) return true;
    return false;
  });
}

int TipInsideLink(const ArmBody& body) {
  for (size_t k = 0; k < body.capsules.size(); ++k) {
    const Capsule& c = body.capsules[k];
    if (c.pointer) continue;
    const Eigen::Vector3d ab = c.b - c.a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((body.tip - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    if ((body.tip - (c.a + t * ab)).norm() < c.radius + body.tip_radius) return static_cast<int>(k);
  }
  return -1;
}

bool PointerCoversTip(const ArmBody& body, const Eigen::Vector3d& eye, double fraction) {
  return AnyRayToTheDisc(body, eye, fraction, [&](const Eigen::Vector3f& o, const Eigen::Vector3f& d, float front,
                                                  float) {
    if (!std::isfinite(front)) return false;
    Eigen::Vector3f n;
    for (const Capsule& cap : body.capsules)
      if (cap.pointer &&
          HitCapsule(o, d, cap.a.cast<float>(), cap.b.cast<float>(), static_cast<float>(cap.radius), &n) < front)
        return true;
    return false;
  });
}

}  // namespace autocal::model
