# A recording's config: the nominal rig, the files and every setting, as for a real
# recording (written by autocal simulate; docs/RECORDING.md).
autocal: 1
name: default
unit: m
rig:
  arm:
    - {convention: hayati, theta_off: 1.5707963267948966, a: 1.3, free: [theta_off, a, alpha, beta]}
    - {convention: dh, s: -0.298, alpha: 1.5707963267948966, free: [theta_off, s, a, alpha]}
    - {convention: hayati, a: 0.4318, free: [theta_off, alpha, beta]}
    - {convention: dh, s: 0.15005, a: 0.0203, alpha: -1.5707963267948966, free: [theta_off, s, a, alpha]}
    - {convention: dh, s: 0.4318, alpha: 1.5707963267948966, free: [theta_off, s, a, alpha]}
    - {convention: dh, alpha: -1.5707963267948966, free: [theta_off, s, a, alpha]}
    - {convention: dh, a: 0.1, free: [theta_off, s, a]}
  head:
    - {convention: dh, s: 0.03, alpha: -1.5707963267948966, free: [theta_off, s, a, alpha]}
    - {convention: hayati, a: -0.25, free: [theta_off, a, alpha, beta]}
    - {convention: dh, alpha: 1.5707963267948966, free: [theta_off, s, a, alpha]}
    - {convention: dh, s: -0.03, free: [theta_off, s]}
  cameras:
    left: {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240, k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]}
    right: {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240, k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]}
data:
  recording:
    left_video: left.avi
    right_video: right.avi
    left_timestamps: left_frames.csv
    right_timestamps: right_frames.csv
    joint_log: joints.csv
    log_offset: 0
solver:
  residual: image
  max_iterations: 200
  function_tolerance: 1e-14
  gradient_tolerance: 1e-10
  parameter_tolerance: 1e-12
  initial_damping: 1e-04
  collapse_ratio: 0.2
  num_threads: 2
  loss: none
  loss_scale: 1
  reject_outliers: false
  outlier_threshold: 4
  max_rejection_rounds: 5
  correlation_threshold: 0.9
check:
  null_threshold: 1e-09
  weak_threshold: 1e-06
  member_threshold: 0.1
tracker:
  settle_tolerance: 2e-04
  settle_time: 0.25
  settle_margin: 0.05
  max_log_gap: 0.05
  pair_tolerance: 0.02
  background: median
  background_frames: 25
  learning_time: 0
  max_buffered_frames: 300
  cue: bright
  bright_threshold: 200
  contrast_threshold: 40
  min_area: 3
  max_area: 400
  min_fill: 0.6
  max_elongation: 1.4
  hue: [0, 180]
  min_saturation: 80
  min_value: 80
  silhouette_direction: [0, -1]
  silhouette_radius: 3
  refine: circle
  max_outline_gap: 100
  circle_switch: 0.15
  min_quality: 0.25
  still_radius: 1
  min_detections: 3
  min_found_fraction: 0.5
  max_spread: 1
validation:
  folds: 5
  seed: 1
  generalise_ratio: 2
