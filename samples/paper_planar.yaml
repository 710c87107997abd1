# The example of Section 5 of Bennett, Geiger & Hollerbach (1991), with the
# geometry pinned in docs/ARCHITECTURE.md §6: a planar two-joint arm, a stereo head with
# one rotation axis per camera, two one-dimensional cameras (only u measured).
# The nominal values below are the paper's start φ0; data.simulate.truth holds
# the paper's "actual" φ. head.0.s is fixed at 0.1 m and sets the unit.
autocal: 1
name: paper_planar
unit: m

rig:
  arm:                                   # arm.0 is A0 (no joint), then joints 1 and 2
    - {convention: dh, theta_off: -0.9, a: 1.1, free: [theta_off, a]}
    - {convention: dh, theta_off: 0.1, a: 1.1, free: [theta_off, a]}
    - {convention: dh, theta_off: 0.1, a: 1.1, free: [theta_off, a]}
  head:                                  # right camera → Ã0 → Ã1(θ_R) → base → Ã2(θ_L) → Ã3 → left camera
    - {convention: dh, s: 0.1, alpha: pi/2}
    - {convention: dh, theta_off: 0.1, a: 0.4, free: [theta_off, a]}
    - {convention: dh, theta_off: 0.1, alpha: -pi/2, free: [theta_off]}
    - {convention: dh, s: 0.11, free: [s]}
  cameras:                               # one-dimensional: f in the image's own unit
    left:  {dimensions: 1, f: 0.06, free: [f]}
    right: {dimensions: 1, f: 0.06, free: [f]}

data:
  simulate:
    truth:
      arm.0.a: 1
      arm.1.a: 1
      arm.2.a: 1
      arm.0.theta_off: -0.8
      arm.1.theta_off: 0
      arm.2.theta_off: 0
      head.1.a: 0.36
      head.3.s: 0.1
      head.1.theta_off: 0
      head.2.theta_off: 0
      left.f: 0.05
      right.f: 0.05
    grid:                                # 3 × 3 × 3 × 3 = 81 configurations
      joint_1: [0, 0.1, 0.2]
      joint_2: [0, 0.1, 0.2]
      cam_right: [0, 0.1, 0.2]
      cam_left: [0, 0.1, 0.2]
    noise: {sigma: 0, seed: 1}

solver:
  residual: image                        # the task-space residual of eq. 13 collapses from φ0
