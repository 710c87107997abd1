#include "sim/motion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

namespace autocal::sim {

bool MotionSampleOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(noise >= 0)) return fail("noise must be ≥ 0 px");
  if (!(exposure >= 0 && exposure < 1)) return fail("exposure must lie in [0, 1) s");
  if (!(blur_noise >= 0)) return fail("blur_noise must be ≥ 0");
  if (!(move_noise >= 0)) return fail("move_noise must be ≥ 0 px");
  if (!(max_blur > 0)) return fail("max_blur must be > 0 px");
  if (!(margin >= 0)) return fail("margin must be ≥ 0 px");
  return true;
}

namespace {

// What a camera frame at t sees of the moving tip: the exposure's mean
// image position over five instants, the streak's length (first to last
// instant) and whether the tip is in front of both cameras and inside both
// images.
struct Exposed {
  Eigen::Vector2d left = Eigen::Vector2d::Zero(), right = Eigen::Vector2d::Zero();
  double blur = 0;
  bool seen = true;
};

Exposed Expose(const model::LoopModel& loop, const Eigen::VectorXd& v, const Path& path, const model::RigLayout& layout,
               double exposure, double margin, double t) {
  constexpr int kSub = 5;
  Exposed e;
  Eigen::Vector2d first_l, first_r, last_l, last_r;
  for (int k = 0; k < kSub; ++k) {
    const double ts = t + exposure * (k / (kSub - 1.0) - 0.5);
    const model::Prediction p = loop.Predict(v.data(), path.At(ts, nullptr));
    e.seen = e.seen && p.in_front_left && p.in_front_right;
    e.left += p.uv_left / kSub, e.right += p.uv_right / kSub;
    if (k == 0) first_l = p.uv_left, first_r = p.uv_right;
    last_l = p.uv_left, last_r = p.uv_right;
  }
  e.blur = std::max((last_l - first_l).norm(), (last_r - first_r).norm());
  e.seen = e.seen && layout.left.InImage(e.left[0], e.left[1], margin) && layout.right.InImage(e.right[0], e.right[1], margin);
  return e;
}

}  // namespace

MotionSampleSet SimulateMotionSamples(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configurations,
                                      const RecordingOptions& recording, const MotionSampleOptions& o) {
  MotionSampleSet out;
  const Path path(configurations, recording, truth.layout.NumJoints());
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  out.log = std::make_shared<model::JointTrajectory>(LogPath(path, recording, &rng, &gauss));

  model::RigLayout layout = truth.layout;
  layout.timed = false;
  const model::Rig untimed = model::WithLayout(truth, layout);
  const model::LoopModel loop(layout);
  const Eigen::VectorXd v = untimed.params.Values();
  const int frames = static_cast<int>(std::floor(path.end() * recording.fps)) + 1;
  out.frames = frames;
  int last_settled = -1;  // the last configuration that gave its settled sample
  std::mt19937_64 move_rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::map<int, std::array<double, 4>> move_errors;
  for (int f = 0; f < frames; ++f) {
    const double t = f / recording.fps + recording.clock_jitter * gauss(rng);
    double noise[4];
    for (double& e : noise) e = gauss(rng);  // drawn for every frame: one frame's noise never depends on another's fate
    bool moving = false;
    path.At(t, &moving);
    if (!path.HeadStillAt(t)) {
      ++out.head_moving;
      continue;
    }
    if (moving && !o.moving) continue;
    const int k = path.ConfigurationAt(t);
    if (!moving && (k == last_settled || t < 0.5 * (path.dwell_begin(k) + path.dwell_end(k)))) continue;
    const Exposed seen = Expose(loop, v, path, truth.layout, o.exposure, o.margin, t);
    const Eigen::Vector2d& uv_l = seen.left;
    const Eigen::Vector2d& uv_r = seen.right;
    const double blur = seen.blur;
    if (!seen.seen) {
      ++out.unseen;
      continue;
    }
    if (blur > o.max_blur) {
      ++out.blurred;
      continue;
    }
    model::Sample s;
    s.t = t;
    s.log = out.log;
    out.log->At(t + o.assumed_offset, &s.readings);
    s.sigma = moving ? std::hypot(o.noise, o.blur_noise * blur) : o.noise;
    if (!moving) last_settled = k;
    // A move's shared error, from its own stream (the frames' draws stay as
    // they are without it).
    double shared[4] = {0, 0, 0, 0};
    if (moving) {
      s.move = k;
      if (o.move_noise > 0) {
        auto [it, added] = move_errors.try_emplace(k);
        if (added)
          for (double& e : it->second) e = o.move_noise * gauss(move_rng);
        std::copy(it->second.begin(), it->second.end(), shared);
      }
    }
    s.u_left = uv_l[0] + s.sigma * noise[0] + shared[0];
    s.v_left = truth.layout.left.dimensions == 2 ? uv_l[1] + s.sigma * noise[1] + shared[1] : 0.0;
    s.u_right = uv_r[0] + s.sigma * noise[2] + shared[2];
    s.v_right = truth.layout.right.dimensions == 2 ? uv_r[1] + s.sigma * noise[3] + shared[3] : 0.0;
    out.samples.push_back(std::move(s));
    ++(moving ? out.moving : out.settled);
  }
  model::WeightBySigma(&out.samples);
  return out;
}

}  // namespace autocal::sim
