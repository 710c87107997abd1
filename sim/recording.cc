#include "sim/recording.h"

#include "sim/move.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>
#include <atomic>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "model/chain.h"
#include "model/loop.h"

namespace autocal::sim {

namespace fs = std::filesystem;

double RecordingOptions::ExposureGain(double t) const {
  if (exposure_step == 0 || t < exposure_step_at) return 1;
  return 1 + exposure_step * (auto_exposure > 0 ? std::exp(-(t - exposure_step_at) / auto_exposure) : 1.0);
}

bool RecordingOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  if (!(fps > 0 && fps <= 1000)) return fail("fps must lie in (0, 1000]");
  if (!(dwell > 0)) return fail("dwell must be > 0 s");
  if (!(arm_speed > 0) || !(head_speed > 0)) return fail("arm_speed and head_speed must be > 0");
  if (!(min_move > 0)) return fail("min_move must be > 0 s");
  if (!(log_rate > 0)) return fail("log_rate must be > 0 Hz");
  if (encoder_bits < 8 || encoder_bits > 32) return fail("encoder_bits must lie in 8…32");
  if (!(encoder_noise >= 0) || !(clock_jitter >= 0) || !(sensor_noise >= 0) || !(flicker >= 0))
    return fail("noise, jitter and flicker must be ≥ 0");
  if (!(defocus >= 0 && defocus <= 10)) return fail("defocus must lie in [0, 10] px");
  if (!(shot_noise >= 0)) return fail("shot_noise must be ≥ 0");
  if (jpeg_quality < 0 || jpeg_quality > 100) return fail("jpeg_quality must lie in 0…100 (0: none)");
  if (!(vignetting >= 0 && vignetting < 1)) return fail("vignetting must lie in [0, 1)");
  if (!(exposure_step > -1 && exposure_step <= 10)) return fail("exposure_step must lie in (−1, 10]");
  if (!(exposure_step_at >= 0)) return fail("exposure_step_at must be ≥ 0 s");
  if (!(auto_exposure >= 0)) return fail("auto_exposure must be ≥ 0 s");
  if (!(clock_jitter < 0.25 / fps)) return fail("clock_jitter must be below a quarter frame");
  if (!(std::abs(clock_drift) <= 1e-3)) return fail("clock_drift must be within ±1e-3 s/s (1000 ppm)");
  if (codec != "MJPG" && codec != "FFV1") return fail("codec must be MJPG or FFV1");
  if (!(tip_radius > 0 && link_radius > 0 && pointer_radius > 0 && distractor_radius > 0))
    return fail("radii must be > 0");
  if (!(background_depth > 0)) return fail("background_depth must be > 0");
  if (!(exposure >= 0 && exposure <= 1.0 / fps)) return fail("exposure must lie in [0, 1/fps] s (0: half a frame)");
  if (blur_subframes < 2 || blur_subframes > 64) return fail("blur_subframes must lie in 2…64");
  if (!(rolling_shutter >= 0 && rolling_shutter < 1.0 / fps)) return fail("rolling_shutter must lie in [0, 1/fps) s");
  return true;
}

Path::Path(const std::vector<Eigen::VectorXd>& q, const RecordingOptions& o, int num_joints)
    : q_(q), num_joints_(num_joints) {
  double t = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    const double move = k == 0 ? 0 : MoveDuration(q[k - 1], q[k], num_joints, o.arm_speed, o.head_speed, o.min_move);
    move_begin_.push_back(t);
    t += move;
    dwell_begin_.push_back(t);
    t += o.dwell;
  }
  end_ = t;
}

double Path::dwell_end(int k) const { return k + 1 < static_cast<int>(q_.size()) ? move_begin_[k + 1] : end_; }

Eigen::VectorXd Path::At(double t, bool* moving) const {
  t = std::clamp(t, 0.0, end_);
  const int k = ConfigurationAt(t);
  if (t >= dwell_begin_[k] || k == 0) {
    if (moving) *moving = false;
    return q_[k];
  }
  if (moving) *moving = true;
  return Move{move_begin_[k], dwell_begin_[k] - move_begin_[k], q_[k - 1], q_[k]}.At(t);
}

model::JointTrajectory LogPath(const Path& path, const RecordingOptions& o, std::mt19937_64* rng,
                               std::normal_distribution<double>* gauss) {
  const double step = 2 * M_PI / std::pow(2.0, o.encoder_bits);
  std::vector<double> times;
  std::vector<Eigen::VectorXd> rows;
  // The video time of log time τ: τ = (t + offset) · (1 + drift). The log's
  // first row is at τ = 0, model/rig.h's t_0, so its time_offset and
  // time_drift are exactly clock_offset and clock_drift.
  const auto video = [&](double tau) { return tau / (1 + o.clock_drift) - o.clock_offset; };
  for (double tau = 0; video(tau) <= path.end(); tau += 1.0 / o.log_rate) {
    Eigen::VectorXd q = path.At(video(tau), nullptr);
    for (int i = 0; i < q.size(); ++i) q[i] = std::round((q[i] + o.encoder_noise * (*gauss)(*rng)) / step) * step;
    times.push_back(tau);
    rows.push_back(std::move(q));
  }
  return model::JointTrajectory(std::move(times), std::move(rows));
}

int Path::ConfigurationAt(double t) const {
  t = std::clamp(t, 0.0, end_);
  return static_cast<int>(std::upper_bound(move_begin_.begin(), move_begin_.end(), t) - move_begin_.begin()) - 1;
}

bool Path::HeadStillAt(double t) const {
  const int k = ConfigurationAt(t);
  if (t >= dwell_begin_[k] || k == 0) return true;
  const int cams = static_cast<int>(q_[k].size()) - num_joints_;
  return q_[k].tail(cams) == q_[k - 1].tail(cams);
}

namespace {

bool InImage(const model::CameraLayout& cam, const Eigen::Vector2d& uv) {
  return uv[0] >= 0 && uv[0] <= cam.width - 1 && uv[1] >= 0 && uv[1] <= cam.height - 1 && cam.InImage(uv[0], uv[1]);
}

}  // namespace

Scene ArmScene(const model::Rig& rig, const Eigen::VectorXd& readings, const RecordingOptions& o) {
  model::ArmBody body = model::ArmBodyAt(rig, readings, {o.link_radius, o.pointer_radius, o.tip_radius});
  Scene scene;
  scene.capsules = std::move(body.capsules);
  scene.tip = body.tip;
  scene.tip_radius = body.tip_radius;
  return scene;
}

CameraFrames::CameraFrames(const model::Rig& truth, const RecordingOptions& o)
    : truth_(truth), o_(o), loop_(truth.layout), renderer_([&] {
        BackgroundOptions bg;
        bg.depth = o.background_depth;
        bg.seed = o.seed;
        return bg;
      }()) {
  values_ = truth.params.Values();
  const model::CameraLayout& cl = truth.layout.left;
  const model::CameraLayout& cr = truth.layout.right;
  rays_left_ = RayMap(cl, values_.data() + truth.params.CameraIndex("left", model::kF));
  rays_right_ = RayMap(cr, values_.data() + truth.params.CameraIndex("right", model::kF));
}

namespace {

// Gaussian noise of `read` grey levels per pixel, and photon noise of
// `shot` grey levels at full scale (its variance in proportion to the
// pixel's level), seeded.
void AddSensorNoise(double read, double shot, std::uint64_t seed, cv::Mat* image) {
  cv::RNG cvrng(seed);
  if (shot == 0) {
    cv::Mat noise(image->size(), CV_16S), wide;
    cvrng.fill(noise, cv::RNG::NORMAL, 0, read);
    image->convertTo(wide, CV_16S);
    wide += noise;
    wide.convertTo(*image, CV_8U);
    return;
  }
  cv::Mat unit(image->size(), CV_32F), level, sigma;
  cvrng.fill(unit, cv::RNG::NORMAL, 0, 1);
  image->convertTo(level, CV_32F);
  cv::sqrt(level * (shot * shot / 255.0) + read * read, sigma);
  level += unit.mul(sigma);
  level.convertTo(*image, CV_8U);
}

// The light at each pixel times 1 − vignetting · (ρ/ρ_corner)², ρ from the
// image's centre.
void Vignette(double vignetting, cv::Mat* image) {
  cv::Mat falloff(image->size(), CV_32F);
  const double cx = (image->cols - 1) / 2.0, cy = (image->rows - 1) / 2.0, corner2 = cx * cx + cy * cy;
  for (int y = 0; y < image->rows; ++y) {
    float* f = falloff.ptr<float>(y);
    for (int x = 0; x < image->cols; ++x)
      f[x] = static_cast<float>(1 - vignetting * ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / corner2);
  }
  cv::Mat light;
  image->convertTo(light, CV_32F);
  light = light.mul(falloff);
  light.convertTo(*image, CV_8U);
}

constexpr int kRollingBands = 24;

}  // namespace

void CameraFrames::Render(bool is_left, const std::function<Eigen::VectorXd(double)>& readings_at, double t,
                          bool moving, std::uint64_t seed, BackgroundCache* cache, cv::Mat* out) const {
  // A rolling shutter exposes row r at t + rolling_shutter · (r/(rows − 1) − ½):
  // while the arm moves the frame is drawn in bands of rows, each at its own
  // time; the camera's pose stays that at t (the head is still while the arm
  // moves, and a moving head gives no samples).
  const int bands = o_.rolling_shutter > 0 && moving ? kRollingBands : 1;
  const Eigen::VectorXd q_t = readings_at(t);
  const Eigen::Isometry3d pose = is_left ? loop_.BaseFromLeft(values_.data(), q_t.data())
                                         : loop_.BaseFromRight(values_.data(), q_t.data());
  if (bands == 1) {
    RenderExposure(is_left, readings_at, t, pose, moving, cache, out);
  } else {
    cv::Mat band;
    for (int b = 0; b < bands; ++b) {
      RenderExposure(is_left, readings_at, t + o_.rolling_shutter * ((b + 0.5) / bands - 0.5), pose, moving, cache,
                     &band);
      if (b == 0) *out = cv::Mat(band.size(), band.type());
      const int r0 = band.rows * b / bands, r1 = band.rows * (b + 1) / bands;
      band.rowRange(r0, r1).copyTo(out->rowRange(r0, r1));
    }
  }
  // The lens's blur and fall-off act on the light, before the sensor adds
  // its noise; the camera's own JPEG comes last.
  if (o_.vignetting > 0) Vignette(o_.vignetting, out);
  if (o_.defocus > 0) cv::GaussianBlur(*out, *out, cv::Size(), o_.defocus, o_.defocus, cv::BORDER_REPLICATE);
  if (o_.sensor_noise > 0 || o_.shot_noise > 0) AddSensorNoise(o_.sensor_noise, o_.shot_noise, seed, out);
  if (o_.jpeg_quality > 0) {
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", *out, jpeg, {cv::IMWRITE_JPEG_QUALITY, o_.jpeg_quality});
    *out = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
  }
}

void CameraFrames::RenderExposure(bool is_left, const std::function<Eigen::VectorXd(double)>& readings_at, double t,
                                  const Eigen::Isometry3d& pose, bool moving, BackgroundCache* cache,
                                  cv::Mat* out) const {
  const RecordingOptions& o = o_;
  const double exposure = o.exposure > 0 ? o.exposure : 0.5 / o.fps;
  const int subframes = o.motion_blur && moving ? o.blur_subframes : 1;
  cv::Mat acc;
  for (int s = 0; s < subframes; ++s) {
    const double ts = subframes == 1 ? t : t + exposure * (s / (subframes - 1.0) - 0.5);
    Scene scene = ArmScene(truth_, readings_at(ts), o);
    scene.gain = static_cast<float>((1.0 + o.flicker * std::sin(2 * M_PI * 7.3 * ts)) * o.ExposureGain(ts));
    if (o.distractor) {
      scene.distractor = true;
      scene.distractor_radius = o.distractor_radius;
      scene.distractor_centre = Eigen::Vector3d(0.3 * std::sin(0.7 * ts), 1.0 + 0.2 * std::cos(0.5 * ts),
                                                -0.25 + 0.15 * std::sin(1.1 * ts));
    }
    cv::Mat img;
    renderer_.Render(scene, is_left ? rays_left_ : rays_right_, pose, &img, 8, cache);
    if (subframes == 1) {
      acc = img;
    } else {
      if (acc.empty()) acc = cv::Mat::zeros(img.size(), CV_32F);
      cv::accumulate(img, acc);
    }
  }
  if (subframes > 1) acc.convertTo(acc, CV_8U, 1.0 / subframes);
  *out = acc;
}

namespace {

// A camera that sees mostly flat grey (outside the room, looking out) gives
// a tracker no background to learn: a warning per such camera.
std::vector<std::string> FlatViewWarnings(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configurations,
                                          const RecordingOptions& o) {
  const model::LoopModel loop(truth.layout);
  const Eigen::VectorXd values = truth.params.Values();
  BackgroundOptions bg;
  bg.depth = o.background_depth;
  const Renderer room(bg);
  std::vector<std::string> warnings;
  for (int cam = 0; cam < 2; ++cam) {
    const std::string name = cam == 0 ? "left" : "right";
    const model::CameraLayout& c = cam == 0 ? truth.layout.left : truth.layout.right;
    const RayMap rays(c, values.data() + truth.params.CameraIndex(name, model::kF));
    double flat = 0;
    for (const Eigen::VectorXd& q : {configurations.front(), configurations.back()})
      flat = std::max(flat, room.FlatShare(rays, cam == 0 ? loop.BaseFromLeft(values.data(), q.data())
                                                          : loop.BaseFromRight(values.data(), q.data())));
    if (flat > 0.5)
      warnings.push_back(name + " camera: " + std::to_string(static_cast<int>(std::round(100 * flat))) +
                         " % of its view is flat grey, no texture: it stands outside the textured room "
                         "(walls at background_depth on every base axis) looking out, so a tracker can "
                         "learn no background; raise recording.background_depth beyond the cameras.");
  }
  return warnings;
}

// The settled configurations with their true image points and visibility.
std::vector<SettledConfiguration> SettledTruth(const model::Rig& truth,
                                               const std::vector<Eigen::VectorXd>& configurations, const Path& path,
                                               const RecordingOptions& o) {
  const model::LoopModel loop(truth.layout);
  const Eigen::VectorXd values = truth.params.Values();
  std::vector<SettledConfiguration> settled;
  for (size_t k = 0; k < configurations.size(); ++k) {
    SettledConfiguration s;
    s.index = static_cast<int>(k);
    s.t_begin = path.dwell_begin(static_cast<int>(k));
    s.t_end = path.dwell_end(static_cast<int>(k));
    s.readings = configurations[k];
    const model::Prediction p = loop.Predict(values.data(), s.readings);
    s.uv_left = p.uv_left;
    s.uv_right = p.uv_right;
    const Scene scene = ArmScene(truth, s.readings, o);
    s.visible_left = p.in_front_left && InImage(truth.layout.left, p.uv_left) &&
                     !Renderer::TipOccluded(scene, loop.BaseFromLeft(values.data(), s.readings.data()));
    s.visible_right = p.in_front_right && InImage(truth.layout.right, p.uv_right) &&
                      !Renderer::TipOccluded(scene, loop.BaseFromRight(values.data(), s.readings.data()));
    settled.push_back(s);
  }
  return settled;
}

// A time on a clock that counts nanoseconds, as a camera driver's and a
// robot's stamps do (and a bag's, so a recording and its bag twin hold the
// same times: tracker/bag_source.h).
double OnNanoseconds(double t) { return std::round(t * 1e9) / 1e9; }

// joints.csv: the log on its own clock; its number of rows.
int WriteJointLog(const model::JointTrajectory& joints, int n, const fs::path& file) {
  std::ostringstream log;
  log << std::setprecision(12) << "t";
  for (int j = 1; j <= n; ++j) log << ",joint_" << j;
  log << ",cam_right,cam_left\n";
  for (int k = 0; k < joints.size(); ++k) {
    log << std::setprecision(15) << OnNanoseconds(kClockStart + joints.times()[k]) << std::setprecision(12);
    for (int i = 0; i < joints.rows()[k].size(); ++i) log << "," << joints.rows()[k][i];
    log << "\n";
  }
  std::ofstream(file.string()) << log.str();
  return joints.size();
}

void WriteFrameTimes(const std::vector<double>& times, const fs::path& file) {
  std::ofstream out(file.string());
  out << std::setprecision(15) << "frame,t\n";  // every nanosecond
  for (size_t f = 0; f < times.size(); ++f) out << f << "," << OnNanoseconds(kClockStart + times[f]) << "\n";
}

// truth_samples.csv: the samples format plus visibility and timing columns.
void WriteTruthSamples(const std::vector<SettledConfiguration>& settled, int n, const fs::path& file) {
  std::ostringstream ts;
  ts << std::setprecision(17) << "t";
  for (int j = 1; j <= n; ++j) ts << ",joint_" << j;
  ts << ",cam_right,cam_left,u_left,v_left,u_right,v_right,visible_left,visible_right,configuration,t_begin,t_end\n";
  for (const SettledConfiguration& s : settled) {
    ts << 0.5 * (s.t_begin + s.t_end);
    for (int i = 0; i < s.readings.size(); ++i) ts << "," << s.readings[i];
    ts << "," << s.uv_left[0] << "," << s.uv_left[1] << "," << s.uv_right[0] << "," << s.uv_right[1] << ","
       << s.visible_left << "," << s.visible_right << "," << s.index << "," << s.t_begin << "," << s.t_end << "\n";
  }
  std::ofstream(file.string()) << ts.str();
}

}  // namespace

bool WriteRecording(const model::Rig& truth, const std::vector<Eigen::VectorXd>& configurations,
                    const RecordingOptions& o, const std::string& dir_name, RecordingSummary* summary,
                    std::string* error, const Progress& progress) {
  if (!o.IsValid(error)) return false;
  const model::CameraLayout& cl = truth.layout.left;
  const model::CameraLayout& cr = truth.layout.right;
  if (cl.dimensions != 2 || cr.dimensions != 2 || cl.width <= 0 || cl.height <= 0 || cr.width <= 0 ||
      cr.height <= 0) {
    *error = "rendering video needs two-dimensional cameras with width and height";
    return false;
  }
  if (configurations.empty()) {
    *error = "there are no configurations to visit";
    return false;
  }
  const fs::path dir(dir_name);
  const int n = truth.layout.NumJoints();
  const Path path(configurations, o, n);
  // One generator in a fixed order (the log's noise, the frames' jitter,
  // the frames' noise seeds), so that a seed gives one recording.
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  summary->warnings = FlatViewWarnings(truth, configurations, o);
  summary->settled = SettledTruth(truth, configurations, path, o);
  for (SettledConfiguration& s : summary->settled) s.t_begin += kClockStart, s.t_end += kClockStart;
  summary->log_rows = WriteJointLog(LogPath(path, o, &rng, &gauss), n, dir / "joints.csv");

  // Frame times: nominal, plus jitter (kept increasing).
  const int frames = static_cast<int>(std::floor(path.end() * o.fps)) + 1;
  std::vector<double> t_left(frames), t_right(frames);
  for (int f = 0; f < frames; ++f) {
    t_left[f] = OnNanoseconds(kClockStart + f / o.fps + o.clock_jitter * gauss(rng)) - kClockStart;
    t_right[f] = OnNanoseconds(kClockStart + f / o.fps + o.clock_jitter * gauss(rng)) - kClockStart;
  }
  WriteFrameTimes(t_left, dir / "left_frames.csv");
  WriteFrameTimes(t_right, dir / "right_frames.csv");

  const int fourcc = o.codec == "FFV1" ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                                        : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  cv::VideoWriter left((dir / "left.avi").string(), fourcc, o.fps, cv::Size(cl.width, cl.height), false);
  cv::VideoWriter right((dir / "right.avi").string(), fourcc, o.fps, cv::Size(cr.width, cr.height), false);
  if (!left.isOpened() || !right.isOpened()) {
    *error = "cannot open a " + o.codec + " video writer in " + dir_name + " (OpenCV built without FFmpeg?)";
    return false;
  }
  std::vector<std::uint64_t> noise_seeds(frames);
  for (int f = 0; f < frames; ++f) noise_seeds[f] = rng();

  // Each camera renders and encodes its own stream on its own thread.
  const CameraFrames frames_of(truth, o);
  std::atomic<int> done{0};
  auto stream = [&](bool is_left) {
    BackgroundCache cache;
    cv::VideoWriter& writer = is_left ? left : right;
    const std::vector<double>& times = is_left ? t_left : t_right;
    for (int f = 0; f < frames; ++f) {
      bool moving = false;
      path.At(times[f], &moving);
      cv::Mat image;
      frames_of.Render(is_left, [&](double ts) { return path.At(ts, nullptr); }, times[f], moving,
                       is_left ? noise_seeds[f] : noise_seeds[f] ^ 0x9e3779b97f4a7c15ULL, &cache, &image);
      writer << image;
      const int d = ++done;
      if (progress && is_left) progress(d / 2, frames);
    }
  };
  std::thread right_thread(stream, false);
  stream(true);
  right_thread.join();
  if (progress) progress(frames, frames);
  left.release();
  right.release();
  summary->frames = frames;
  summary->duration = path.end();
  WriteTruthSamples(summary->settled, n, dir / "truth_samples.csv");
  return true;
}

}  // namespace autocal::sim
