# The built-in default experiment: a short simulated recording of the rig of
# samples/stereo_arm6.yaml (a PUMA 560 in front of a verging stereo head with two
# distorted 640×480 cameras), small enough to simulate, track, calibrate and
# validate in well under a minute: `autocal run` with no argument runs it (about
# 40 s). Its 60 configurations are planned (plan: below) within the PUMA's
# published joint limits, for identifiability and image coverage. `autocal simulate samples/default.yaml --out DIR` only renders it;
# DIR/recording.yaml is then the config of that recording, as for a real one.
#
# Arm: the published PUMA 560 nominal D-H table (d = 0.672, 0, 0.15005, 0.4318,
# 0, 0 m; a = 0, 0.4318, 0.0203, 0, 0, 0 m; α = π/2, 0, −π/2, π/2, −π/2, 0), with
# Hayati links where consecutive axes are parallel (arm.0: the head's pan axis
# and joint 1, both vertical; arm.2: joints 2 and 3), and a pointer whose tip is
# 0.1 m off the last axis (arm.6.a). The robot stands 1.3 m in front of the head,
# its base 0.97 m below it, so joint 1's s is 0.672 − 0.97.
# Head: two 640×480 cameras (f ≈ 600 px, k1 ≈ −0.25, k2 ≈ 0.1), pan axes
# vertical and 0.25 m apart (head.1.a), focal points 3 cm ahead of the axes.
# Joint limits (`limits`, rad) are the PUMA 560's published ones (Corke's
# Robotics Toolbox): ±160°, −45…225°, −225…45°, −110…170°, −100…100°, ±266°;
# the camera pan axes turn −0.4…0.2 rad.
# One length must be fixed to set the unit (paper eq. 29): a2 = 0.4318 m, the
# machined upper-arm length, is taken as exact. Negative cam_left and cam_right readings
# turn both cameras inwards (verging).
#
# The true rig (data.simulate.truth) is the nominal one plus realistic errors,
# drawn once: σ = 1 mm on lengths, 1 mrad on angles, 1 % on f, 5 px on the
# principal point, 0.002 on aspect, 0.01 on k1 and k2.
autocal: 1
name: default
unit: m

rig:
  tip_radius: 0.008   # m: the tip is a ball, whose image's centroid the model predicts (docs/CONFIG.md)
  arm:
    - {convention: hayati, theta_off: pi/2, a: 1.3, free: [theta_off, a, alpha, beta]}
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
    left:  {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240,
            k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]}
    right: {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240,
            k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]}

data:
  simulate:
    truth:
      arm.0.theta_off: 1.571662
      arm.0.a: 1.300804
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
      left.f: 594.656070
      left.aspect: 1.000947
      left.u_off: -325.042405
      left.v_off: -243.012849
      left.k1: -0.241159
      left.k2: 0.107939
      right.f: 600.007493
      right.aspect: 0.997292
      right.u_off: -331.131208
      right.v_off: -239.372028
      right.k1: -0.250567
      right.k2: 0.110422
    plan: {}                       # planned configurations: the `plan` section below (docs/PLAN.md)
    noise: {sigma: 0.3, seed: 1}   # pixels, per coordinate (samples-only simulation)
    recording:                     # the rendered recording (docs/RECORDING.md)
      fps: 30
      dwell: 0.5                   # s still at each configuration
      codec: MJPG
      sensor_noise: 1.0            # grey levels
      motion_blur: true
      log_rate: 200                # Hz
      clock_offset: 0.013          # s, joint log clock minus video clock
      seed: 1

solver:
  residual: image
  # The tracked tips' errors have heavy tails (a median of 0.015 px, a few
  # tips next to a dark link 0.1–0.2 px off): a Huber loss at about 1.5 times
  # the typical σ̂ keeps those from pulling the estimate (docs/TRACKER.md).
  loss: huber
  loss_scale: 0.03

validation:
  folds: 5                         # k-fold held-out configurations (docs/CONFIG.md)

live:                              # `autocal live` against `autocal sim-robot samples/default.yaml` (docs/LIVE.md)
  robot: tcp://127.0.0.1:7000
  left: http://127.0.0.1:7001/left.mjpg
  right: http://127.0.0.1:7001/right.mjpg
  stop: {tip_std: 0.0005, max_configurations: 60, max_time: 900}   # 0.5 mm predicted tip uncertainty

plan:                              # `autocal plan` and data.simulate.plan (docs/PLAN.md)
  count: 60
  criterion: d                     # D-optimal: the smallest confidence volume of all 52 parameters
  head_poses: 10                   # the head holds still at 10 poses …
  min_run: 6                       # … for at least 6 configurations each
  seed: 3
