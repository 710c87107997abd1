# A wide head close to the arm: the PUMA 560 of samples/default.yaml 0.55 m
# in front of a stereo head of two 185° fisheye cameras (the equidistant
# model of Kannala and Brandt, cv::fisheye's; docs/CONFIG.md, "Camera
# models"), 800×800 pixels, each lens imaging a disc of 390 px radius. The
# arm reaches around the cameras, so the tip is seen out to the rim of the
# disc, where its image is squashed along the radius.
#
# The lens: f ≈ 237 px, k1 ≈ 0.02, k2 ≈ −0.005 (k3, k4 0), so that a ray
# 92.5° off the axis images at the disc's rim: 237 · θ_d(92.5°) ≈ 390 px.
# The rest of the rig, its joint limits and its unit (a2 fixed) are the
# default's. The true rig (data.simulate.truth) is the nominal one plus
# errors drawn once: σ = 1 mm, 1 mrad, 1 % on f, 5 px on the principal
# point, 0.002 on aspect, 0.005 on k1 and 0.002 on k2.
autocal: 1
name: fisheye_head
unit: m

rig:
  tip_radius: 0.015   # m: a 30 mm ball, which the lens images 3.5–6.5 px in radius at the arm's 1–0.55 m
  arm:
    - {convention: hayati, theta_off: pi/2, a: 0.55, free: [theta_off, a, alpha, beta]}
    - {convention: dh, s: -0.298, alpha: pi/2, limits: [-2.7925, 2.7925], free: [theta_off, s, a, alpha]}
    - {convention: hayati, a: 0.4318, limits: [-0.7854, 3.927], free: [theta_off, alpha, beta]}   # a2 fixed: sets the unit
    - {convention: dh, s: 0.15005, a: 0.0203, alpha: -pi/2, limits: [-3.927, 0.7854], free: [theta_off, s, a, alpha]}
    - {convention: dh, s: 0.4318, alpha: pi/2, limits: [-1.9199, 2.9671], free: [theta_off, s, a, alpha]}
    - {convention: dh, alpha: -pi/2, limits: [-1.7453, 1.7453], free: [theta_off, s, a, alpha]}
    - {convention: dh, a: 0.1, limits: [-4.6426, 4.6426], free: [theta_off, s, a]}     # the pointer tip
  head:
    - {convention: dh, s: 0.03, alpha: -pi/2, free: [theta_off, s, a, alpha]}
    - {convention: hayati, a: -0.25, limits: [-0.4, 0.2], free: [theta_off, a, alpha, beta]}
    - {convention: dh, alpha: pi/2, limits: [-0.4, 0.2], free: [theta_off, s, a, alpha]}
    - {convention: dh, s: -0.03, free: [theta_off, s]}
  cameras:
    left:  {model: equidistant, dimensions: 2, width: 800, height: 800, image_circle: 390,
            f: 237, u_off: -400, v_off: -400, k1: 0.02, k2: -0.005, free: [f, aspect, u_off, v_off, k1, k2]}
    right: {model: equidistant, dimensions: 2, width: 800, height: 800, image_circle: 390,
            f: 237, u_off: -400, v_off: -400, k1: 0.02, k2: -0.005, free: [f, aspect, u_off, v_off, k1, k2]}

data:
  simulate:
    truth:
      arm.0.theta_off: 1.571662
      arm.0.a: 0.550804
      arm.0.alpha: -0.001978
      arm.0.beta: -0.000147
      arm.1.theta_off: 0.000568
      arm.1.a: 0.000427
      arm.1.s: -0.299027
      arm.1.alpha: 1.570040
      arm.2.theta_off: 0.000262
      arm.2.beta: -0.000209
      arm.2.alpha: -0.001697
      arm.3.theta_off: 0.000009
      arm.3.a: 0.018971
      arm.3.s: 0.150137
      arm.3.alpha: -1.569419
      arm.4.theta_off: 0.001414
      arm.4.a: 0.001181
      arm.4.s: 0.430055
      arm.4.alpha: 1.571368
      arm.5.theta_off: -0.000597
      arm.5.a: -0.001385
      arm.5.s: 0.000188
      arm.5.alpha: -1.570059
      arm.6.theta_off: 0.002284
      arm.6.a: 0.099710
      arm.6.s: 0.001356
      head.0.theta_off: -0.003757
      head.0.s: 0.030412
      head.0.a: -0.000397
      head.0.alpha: -1.570830
      head.1.theta_off: -0.000687
      head.1.a: -0.248924
      head.1.alpha: -0.000289
      head.1.beta: 0.001067
      head.2.theta_off: 0.001113
      head.2.s: -0.001093
      head.2.a: -0.000198
      head.2.alpha: 1.570692
      head.3.theta_off: -0.000231
      head.3.s: -0.030922
      left.f: 236.393564
      left.aspect: 1.001023
      left.u_off: -401.130481
      left.v_off: -401.575342
      left.k1: 0.015350
      left.k2: -0.005427
      right.f: 239.635244
      right.aspect: 1.000848
      right.u_off: -394.815605
      right.v_off: -398.755486
      right.k1: 0.021974
      right.k2: -0.004629
    plan: {}
    noise: {sigma: 0.3, seed: 1}
    recording:
      fps: 30
      dwell: 0.5
      codec: MJPG
      sensor_noise: 1.0
      motion_blur: true
      log_rate: 200
      clock_offset: 0.013
      seed: 1

tracker:
  # The tip is imaged 3–12 px in radius (the arm comes within 0.3 m of the
  # lenses), up to 450 px in area, and squashed along the image's radius by
  # up to 1.7 at the disc's rim.
  max_area: 1000
  max_elongation: 1.8

solver:
  residual: image
  loss: huber
  loss_scale: 0.03

validation:
  folds: 5

plan:
  count: 60
  criterion: d
  head_poses: 10
  min_run: 6
  seed: 3
