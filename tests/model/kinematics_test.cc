// Forward kinematics of the factor chains against an independent second
// formulation: the closed-form 4×4 D-H and Hayati matrices multiplied as in
// paper eq. (1), and the head chains of eqs. (5)–(6) inverted explicitly.
#include <gtest/gtest.h>

#include <random>

#include "model/chain.h"
#include "model/loop.h"
#include "tests/common/random_rig.h"

namespace autocal::model {
namespace {

Eigen::Matrix4d Link(const Rig& rig, const std::string& chain, int j, Convention c, double reading) {
  auto value = [&](const char* p) {
    const int i = rig.params.LinkIndex(chain, j, p);
    return i < 0 ? 0.0 : rig.params[i].value;
  };
  return LinkMatrix(c, value("theta_off") + reading, value("s"), value("a"), value("alpha"),
                    value("beta"));
}

TEST(ModelKinematics, ChainsEqualProductsOfClosedFormLinkMatrices) {
  std::mt19937_64 rng(3);
  for (int k = 0; k < 200; ++k) {
    const testing::RandomCase c = testing::DrawRandomCase(rng, false);
    const Rig& rig = c.rig;
    const int n = rig.layout.NumJoints();
    const Eigen::VectorXd& q = c.sample.readings;
    // Eq. (1): T = A0 A1 … An; P is its origin (eq. 2).
    Eigen::Matrix4d base_from_tip = Link(rig, "arm", 0, rig.layout.arm[0], 0.0);
    for (int j = 1; j <= n; ++j) base_from_tip *= Link(rig, "arm", j, rig.layout.arm[j], q[j - 1]);
    // Eq. (5): x_R = Ã0 Ã1 x; eq. (6): x = Ã2 Ã3 x_L.
    const Eigen::Matrix4d right_from_base = Link(rig, "head", 0, rig.layout.head[0], 0.0) *
                                            Link(rig, "head", 1, rig.layout.head[1], q[n]);
    const Eigen::Matrix4d base_from_left = Link(rig, "head", 2, rig.layout.head[2], q[n + 1]) *
                                           Link(rig, "head", 3, rig.layout.head[3], 0.0);
    const LoopModel loop(rig.layout);
    const Eigen::VectorXd v = rig.params.Values();
    EXPECT_LT((loop.BaseFromTip(v.data(), q.data()).matrix() - base_from_tip).norm(), 1e-12);
    EXPECT_LT((loop.BaseFromLeft(v.data(), q.data()).matrix() - base_from_left).norm(), 1e-12);
    EXPECT_LT((loop.BaseFromRight(v.data(), q.data()).matrix() - right_from_base.inverse()).norm(),
              1e-12);
  }
}

TEST(ModelKinematics, DhLinkMatrixMatchesItsDefinition) {
  // A = Rot(z,θ) Trans(z,s) Trans(x,a) Rot(x,α), built from elementary matrices.
  const double th = 0.7, s = 0.3, a = -0.4, al = 1.1, be = -0.2;
  Eigen::Affine3d rz(Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()));
  Eigen::Affine3d tz(Eigen::Translation3d(0, 0, s)), tx(Eigen::Translation3d(a, 0, 0));
  Eigen::Affine3d rx(Eigen::AngleAxisd(al, Eigen::Vector3d::UnitX()));
  Eigen::Affine3d ry(Eigen::AngleAxisd(be, Eigen::Vector3d::UnitY()));
  EXPECT_LT((LinkMatrix(Convention::kDH, th, s, a, al, 0.0) - (rz * tz * tx * rx).matrix()).norm(), 1e-14);
  // Hayati: Rot(z,θ) Trans(x,a) Rot(x,α) Rot(y,β); s plays no part.
  EXPECT_LT((LinkMatrix(Convention::kHayati, th, 9.0, a, al, be) - (rz * tx * rx * ry).matrix()).norm(),
            1e-14);
}

TEST(ModelKinematics, PaperPlanarTipIsInTheBasePlaneAndInFrontOfBothCameras) {
  // docs/ARCHITECTURE.md §6: in the Section 5 geometry the tip is in front of both cameras,
  // 2–3 m away, 40–70° off axis, with about 7° between the lines of sight.
  RigLayout layout;
  layout.arm = {Convention::kDH, Convention::kDH, Convention::kDH};
  layout.left.dimensions = layout.right.dimensions = 1;
  Rig rig(layout);
  auto set = [&](const std::string& name, double v) { rig.params[rig.params.Find(name)].value = v; };
  set("arm.0.a", 1); set("arm.1.a", 1); set("arm.2.a", 1); set("arm.0.theta_off", -0.8);
  set("head.0.s", 0.1); set("head.0.alpha", M_PI / 2); set("head.1.a", 0.36);
  set("head.2.alpha", -M_PI / 2); set("head.3.s", 0.1); set("left.f", 0.05); set("right.f", 0.05);
  const LoopModel loop(layout);
  const Eigen::VectorXd v = rig.params.Values();
  for (double q1 : {0.0, 0.1, 0.2})
    for (double q2 : {0.0, 0.1, 0.2})
      for (double qr : {0.0, 0.1, 0.2})
        for (double ql : {0.0, 0.1, 0.2}) {
          const Prediction p = loop.Predict(v.data(), Eigen::Vector4d(q1, q2, qr, ql));
          ASSERT_TRUE(p.in_front_left && p.in_front_right);
          EXPECT_NEAR(p.tip_in_base.z(), 0.0, 1e-12);
          for (const Eigen::Vector3d& t : {p.tip_in_left, p.tip_in_right}) {
            EXPECT_GT(t.norm(), 2.9);
            EXPECT_LT(t.norm(), 3.3);
            const double off_axis = std::acos(-t.z() / t.norm()) * 180 / M_PI;
            EXPECT_GT(off_axis, 30.0);
            EXPECT_LT(off_axis, 73.0);
          }
          const Eigen::Vector3d dl = loop.BaseFromLeft(v.data(), Eigen::Vector4d(q1, q2, qr, ql).data()).linear() * p.tip_in_left;
          const Eigen::Vector3d dr = loop.BaseFromRight(v.data(), Eigen::Vector4d(q1, q2, qr, ql).data()).linear() * p.tip_in_right;
          const double between = std::acos(dl.normalized().dot(dr.normalized())) * 180 / M_PI;
          EXPECT_GT(between, 6.0);
          EXPECT_LT(between, 8.0);
        }
}

}  // namespace
}  // namespace autocal::model
