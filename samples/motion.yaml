# Samples from every frame: the default experiment's rig and its 60
# planned configurations, but with a sample from every 30 fps frame along the
# moves between them (the head still, the arm moving), not only one per
# settled configuration, and the joint log's clock 40 ms ahead of the cameras'.
# Simulated at the samples level (sim/motion.h): each frame sees the true tip
# where the arm is at the frame's time, blurred over a 4 ms exposure, with
# σ = 0.05 px for a still tip growing with the blur (the `sigma` column); the
# solve interpolates the joint log at each frame's time plus the clock offset,
# which it finds with the rig (solver.time_offset). Nothing is rendered: the
# tracker's samples from the moving arm are the next step (docs/TRACKER.md).
#
#   autocal run samples/motion.yaml
#
# The rig, its truth and the plan are samples/default.yaml's; see there.
autocal: 1
name: motion
unit: m

rig:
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
    noise: {sigma: 0.05, seed: 1}  # px per coordinate in one frame of a still tip
    recording:                     # the path and clocks of the recording (nothing is rendered with motion)
      fps: 30
      dwell: 0.5                   # s still at each configuration
      log_rate: 200                # Hz
      clock_offset: 0.040          # s, joint log clock minus video clock: 40 ms, found by the solve
      seed: 1
    motion: {exposure: 0.004, blur_noise: 0.1, max_blur: 8}   # every frame a sample (docs/CONFIG.md)

solver:
  residual: image
  time_offset: {free: true, start: 0}   # each camera's clock against the joint log, started at 0

validation:
  folds: 5                         # k-fold held-out configurations (docs/CONFIG.md)

plan:                              # `autocal plan` and data.simulate.plan (docs/PLAN.md)
  count: 60
  criterion: d                     # D-optimal: the smallest confidence volume of all 52 parameters
  head_poses: 10                   # the head holds still at 10 poses …
  min_run: 6                       # … for at least 6 configurations each
  seed: 3
