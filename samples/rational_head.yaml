# A wide rational lens on the default head: the PUMA 560 of samples/
# default.yaml seen by two 800×600 cameras with OpenCV's rational model
# (k1–k6 with p1 p2, CALIB_RATIONAL_MODEL; ROS rational_polynomial), the
# lens of depth and wide RGB modules whose factory calibration uses it
# (docs/CONFIG.md, "Camera models"): about 100° by 80° across.
#
# The lens: f ≈ 420 px, k1 ≈ 0.3, k4 ≈ 0.55 (the others 0), a barrel that
# keeps the tip's image nearly round out to the corners, 51° off the axis
# (its elongation there 1.14, where a pinhole's would be 1.6). Free: k1 k2
# and k4. All six radial coefficients cannot be told apart over this field
# (`autocal check` finds two null directions among them, and with k5 free
# too a weak one); the ratio's first terms bend as far as the samples see.
# The rest of the rig, its joint limits, its unit
# (a2 fixed), its tip's ball and its plan are the default's.
# The true rig (data.simulate.truth) is the default's, its cameras' f
# scaled to 420, and errors drawn once on the lens: 0.01 on k1 and k4,
# 0.005 on k2.
autocal: 1
name: rational_head
unit: m

rig:
  tip_radius: 0.008   # m: the default's ball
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
    left:  {model: rational_opencv, dimensions: 2, width: 800, height: 600, f: 420, u_off: -400, v_off: -300,
            k1: 0.3, k4: 0.55, free: [f, aspect, u_off, v_off, k1, k2, k4]}
    right: {model: rational_opencv, dimensions: 2, width: 800, height: 600, f: 420, u_off: -400, v_off: -300,
            k1: 0.3, k4: 0.55, free: [f, aspect, u_off, v_off, k1, k2, k4]}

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
      left.f: 416.259249
      left.aspect: 1.000947
      left.u_off: -405.042405
      left.v_off: -303.012849
      left.k1: 0.308841
      left.k2: 0.003970
      left.k4: 0.541200
      right.f: 420.005245
      right.aspect: 0.997292
      right.u_off: -411.131208
      right.v_off: -299.372028
      right.k1: 0.290567
      right.k2: -0.004420
      right.k4: 0.556900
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

plan:                              # `autocal plan` and data.simulate.plan (docs/PLAN.md)
  count: 60
  criterion: d                     # D-optimal: the smallest confidence volume of all 54 parameters
  head_poses: 10                   # the head holds still at 10 poses …
  min_run: 6                       # … for at least 6 configurations each
  seed: 3
