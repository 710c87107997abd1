# Two arms, one pair of cameras: two UR5-like arms (samples/fixed_cameras.yaml's)
# on one base, the second 0.5 m to the first's right and tilted 0.3 rad, as a
# dual-arm robot's torso places them, with two fixed 640×480 cameras looking at
# both workspaces. rig.arms names each arm; its links are arm.<name>.<j>.*, and
# a sample's `arm` column says which arm it is of (docs/CONFIG.md, "Several
# arms"). The solve estimates both arms and the shared cameras together, so
# each arm's samples pin the cameras for the other.
#
# The base frame is the first arm's base (the cameras are fixed), so
# arm.left.0 and arm.left.1's theta_off and s stay fixed; the second arm's
# base link arm.right.0 and arm.right.1's theta_off and s place it against
# the first and are free. One length sets the unit: arm.left.2.a; the second
# arm's upper arm is then measured (arm.right.2.a is free).
#
# The truth (data.simulate.truth) is the nominal rig plus σ = 1 mm, 1 mrad
# errors on every free arm parameter, cameras 3–5 cm and about 2° away from
# their nominal poses, focal lengths 2 % off and principal points 5–8 px off.
# Each simulated configuration is visited by both arms (the same joint
# readings), kept where both cameras see the arm's marker.
autocal: 1
name: dual_arm
unit: m

rig:
  arms:
    left:
      - {convention: hayati, free: []}  # arm.left.0: the base frame to joint 1's axis (the gauge: fixed)
      - {convention: dh, theta_off: 3.14159265359, s: 0.089159, alpha: 1.57079632679, free: [a, alpha], limits: [-6.2832, 6.2832]}
      - {convention: hayati, theta_off: 3.14159265359, a: 0.425, free: [theta_off, alpha, beta], limits: [-6.2832, 6.2832]}   # a fixed: sets the unit
      - {convention: hayati, a: 0.39225, free: [theta_off, a, alpha, beta], limits: [-3.1416, 3.1416]}
      - {convention: dh, theta_off: 3.14159265359, s: 0.10915, alpha: 1.57079632679, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832]}
      - {convention: dh, theta_off: 3.14159265359, s: 0.09465, alpha: 1.57079632679, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832]}
      - {convention: dh, s: 0.1023, a: 0.1, free: [theta_off, s, a], limits: [-6.2832, 6.2832]}    # the marker, 10 cm off the flange axis
    right:
      - {convention: dh, theta_off: -1.57079632679, a: 0.5, alpha: 0.3, free: [theta_off, s, a, alpha]}  # arm.right.0: from the first arm's base
      - {convention: dh, theta_off: 3.14159265359, s: 0.089159, alpha: 1.57079632679, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832]}
      - {convention: hayati, theta_off: 3.14159265359, a: 0.425, free: [theta_off, a, alpha, beta], limits: [-6.2832, 6.2832]}
      - {convention: hayati, a: 0.39225, free: [theta_off, a, alpha, beta], limits: [-3.1416, 3.1416]}
      - {convention: dh, theta_off: 3.14159265359, s: 0.10915, alpha: 1.57079632679, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832]}
      - {convention: dh, theta_off: 3.14159265359, s: 0.09465, alpha: 1.57079632679, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832]}
      - {convention: dh, s: 0.1023, a: 0.1, free: [theta_off, s, a], limits: [-6.2832, 6.2832]}
  cameras:
    left:  {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240, free: [f, aspect, u_off, v_off],
            pose: {position: [1.9, 0.1, 0.9], look_at: [0.3, -0.25, 0.3]}}
    right: {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240, free: [f, aspect, u_off, v_off],
            pose: {position: [1.9, -0.6, 0.9], look_at: [0.3, -0.25, 0.3]}}

data:
  simulate:
    truth:
      left.pose: {position: [1.93, 0.07, 0.94], look_at: [0.28, -0.22, 0.27]}
      right.pose: {position: [1.87, -0.63, 0.87], look_at: [0.32, -0.27, 0.33]}
      left.f: 612
      left.u_off: -326
      left.v_off: -235
      right.f: 589
      right.u_off: -314
      right.v_off: -247
      arm.left.1.a: -0.000256
      arm.left.1.alpha: 1.571308
      arm.left.2.theta_off: 3.141367
      arm.left.2.alpha: -0.000315
      arm.left.2.beta: -0.000930
      arm.left.3.theta_off: -0.000213
      arm.left.3.a: 0.393362
      arm.left.3.alpha: 0.000424
      arm.left.3.beta: 0.001037
      arm.left.4.theta_off: 3.141842
      arm.left.4.s: 0.109545
      arm.left.4.a: 0.000185
      arm.left.4.alpha: 1.569130
      arm.left.5.theta_off: 3.142448
      arm.left.5.s: 0.095156
      arm.left.5.a: 0.000499
      arm.left.5.alpha: 1.569105
      arm.left.6.theta_off: -0.001744
      arm.left.6.s: 0.101410
      arm.left.6.a: 0.099532
      arm.right.0.theta_off: -1.570491
      arm.right.0.s: -0.000046
      arm.right.0.a: 0.500521
      arm.right.0.alpha: 0.299358
      arm.right.1.theta_off: 3.141901
      arm.right.1.s: 0.089553
      arm.right.1.a: -0.000661
      arm.right.1.alpha: 1.572514
      arm.right.2.theta_off: 3.142149
      arm.right.2.a: 0.425812
      arm.right.2.alpha: 0.001197
      arm.right.2.beta: -0.000620
      arm.right.3.theta_off: -0.000740
      arm.right.3.a: 0.391906
      arm.right.3.alpha: -0.000106
      arm.right.3.beta: 0.000632
      arm.right.4.theta_off: 3.141841
      arm.right.4.s: 0.108703
      arm.right.4.a: -0.000957
      arm.right.4.alpha: 1.570276
      arm.right.5.theta_off: 3.142814
      arm.right.5.s: 0.093842
      arm.right.5.a: 0.000245
      arm.right.5.alpha: 1.571223
      arm.right.6.theta_off: -0.001490
      arm.right.6.s: 0.102348
      arm.right.6.a: 0.101306
    random:                        # uniform over the joints' ranges, kept where both cameras see the marker
      count: 150
      seed: 5
      margin: 20
      ranges: {joint_1: [-1.2, 1.2], joint_2: [-2.8, -0.4], joint_3: [-2.5, 2.5], joint_4: [-3.1, 3.1],
               joint_5: [-3.1, 3.1], joint_6: [-3.1, 3.1]}
    noise: {sigma: 0.3, seed: 1}   # pixels, per coordinate

solver:
  residual: image

validation:
  folds: 5
