#include "model/chain.h"

#include <cmath>
#include <limits>

#include "base/check.h"

namespace autocal::model {

void Chain::AppendLink(const ParameterTable& table, const std::string& chain, int link,
                       Convention convention, int reading, bool inverted) {
  auto index = [&](const char* name) {
    const int i = table.LinkIndex(chain, link, name);
    AUTOCAL_CHECK(i >= 0, chain << "." << link << "." << name << " is not in the table");
    return i;
  };
  std::vector<Elementary> factors;
  factors.push_back({Motion::kRotZ, index("theta_off"), reading});
  if (convention == Convention::kDH) {
    factors.push_back({Motion::kTransZ, index("s")});
    factors.push_back({Motion::kTransX, index("a")});
    factors.push_back({Motion::kRotX, index("alpha")});
  } else {
    factors.push_back({Motion::kTransX, index("a")});
    factors.push_back({Motion::kRotX, index("alpha")});
    factors.push_back({Motion::kRotY, index("beta")});
  }
  if (inverted) {
    for (auto it = factors.rbegin(); it != factors.rend(); ++it) {
      Elementary e = *it;
      e.sign = -1;
      elements_.push_back(e);
    }
  } else {
    elements_.insert(elements_.end(), factors.begin(), factors.end());
  }
}

namespace {

// Column of the frame's rotation that is the factor's axis: x 0, y 1, z 2.
int AxisColumn(Motion m) {
  switch (m) {
    case Motion::kTransX:
    case Motion::kRotX:
      return 0;
    case Motion::kRotY:
      return 1;
    default:  // kRotZ, kTransZ
      return 2;
  }
}

bool IsRotation(Motion m) {
  return m == Motion::kRotZ || m == Motion::kRotX || m == Motion::kRotY;
}

// rot ← rot·Rot(axis, q) given c = cos q, s = sin q: only the two columns
// orthogonal to the axis change.
void RotateAbout(int axis, double c, double s, Eigen::Matrix3d* rot) {
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;  // right-handed (i, j, axis)
  const Eigen::Vector3d ci = rot->col(i), cj = rot->col(j);
  rot->col(i) = c * ci + s * cj;
  rot->col(j) = c * cj - s * ci;
}

}  // namespace

Eigen::Isometry3d Chain::Evaluate(const double* params, const double* readings,
                                  std::vector<FactorPose>* factors, TrigCache* cache) const {
  if (cache && cache->q.size() != elements_.size()) {
    cache->q.assign(elements_.size(), std::numeric_limits<double>::quiet_NaN());
    cache->c.resize(elements_.size());
    cache->s.resize(elements_.size());
  }
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  if (factors) factors->resize(elements_.size());
  for (size_t k = 0; k < elements_.size(); ++k) {
    const Elementary& e = elements_[k];
    double q = params[e.param];
    if (e.reading >= 0) q += readings[e.reading];
    q *= e.sign;
    const int axis = AxisColumn(e.motion);
    const bool rotation = IsRotation(e.motion);
    if (factors) {
      FactorPose& f = (*factors)[k];
      f.axis = rot.col(axis);  // the factor's axis in the root frame
      f.origin = pos;
      f.rotation = rotation;
      f.sign = e.sign;
      f.param = e.param;
    }
    if (q == 0.0) continue;  // common: α = 0, s = 0 … (saves the sin/cos)
    if (!rotation) {
      pos += q * rot.col(axis);
    } else if (cache) {
      if (cache->q[k] != q) {
        cache->q[k] = q;
        cache->c[k] = std::cos(q);
        cache->s[k] = std::sin(q);
      }
      RotateAbout(axis, cache->c[k], cache->s[k], &rot);
    } else {
      RotateAbout(axis, std::cos(q), std::sin(q), &rot);
    }
  }
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = rot;
  out.translation() = pos;
  return out;
}

Eigen::Matrix4d LinkMatrix(Convention c, double theta, double s, double a, double alpha,
                           double beta) {
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d m;
  if (c == Convention::kDH) {
    // The textbook D-H matrix (e.g. Paul 1981), written out term by term.
    m << ct, -st * ca, st * sa, a * ct,  //
        st, ct * ca, -ct * sa, a * st,   //
        0, sa, ca, s,                    //
        0, 0, 0, 1;
  } else {
    // Hayati: Rot(z,θ)Trans(x,a)Rot(x,α)Rot(y,β), multiplied out by hand.
    const double cb = std::cos(beta), sb = std::sin(beta);
    m << ct * cb - st * sa * sb, -st * ca, ct * sb + st * sa * cb, a * ct,  //
        st * cb + ct * sa * sb, ct * ca, st * sb - ct * sa * cb, a * st,    //
        -ca * sb, sa, ca * cb, 0,                                          //
        0, 0, 0, 1;
  }
  return m;
}

}  // namespace autocal::model
