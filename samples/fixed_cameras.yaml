# Fixed cameras (eye-to-hand): a UR5-like arm (samples/urdf/ur5.urdf) with two
# 640×480 cameras on stands at its base, looking at its workspace; the tracked
# point is a marker on a pointer 10 cm off the flange axis. The README tour walks it:
#
#   autocal import urdf samples/urdf/ur5.urdf --base base_link --tip ee_link \
#       --tip-offset 0.02,0.1,0 --out arm.yaml        # rig.arm below, verbatim
#   autocal run samples/fixed_cameras.yaml
#
# rig.head is absent, so the cameras are fixed and given by their poses: here
# where they stand and what they look at, measured with a tape (a few cm and
# degrees off, like a real set-up). autocal maps each pose onto six head
# parameters, frees them, and (solver.initialize: auto, the default) starts
# from poses it finds from the data: PnP on the nominal arm's tip positions.
# The samples have no cam_right/cam_left columns: fixed cameras have no axes.
#
# The truth (data.simulate.truth) is the nominal arm plus σ = 1 mm, 1 mrad
# errors, cameras 3–5 cm and about 2° away from their nominal poses, focal
# lengths 2 % off and principal points 5–8 px off.
autocal: 1
name: fixed_cameras
unit: m

rig:
  arm:
    - {convention: hayati, free: []}  # arm.0: base link: base_link → the axis of shoulder_pan_joint
    - {convention: dh, theta_off: 3.14159265359, s: 0.089159, alpha: 1.570796326795, free: [a, alpha], limits: [-6.2832, 6.2832], joint: shoulder_pan_joint}  # arm.1: shoulder_pan_joint (to the axis of shoulder_lift_joint)
    - {convention: hayati, theta_off: 3.14159265359, a: 0.425, free: [theta_off, alpha, beta], limits: [-6.2832, 6.2832], joint: shoulder_lift_joint}  # arm.2: shoulder_lift_joint (to the axis of elbow_joint, parallel: Hayati); a fixed: sets the unit
    - {convention: hayati, a: 0.39225, free: [theta_off, a, alpha, beta], limits: [-3.1416, 3.1416], joint: elbow_joint}  # arm.3: elbow_joint (to the axis of wrist_1_joint, parallel: Hayati)
    - {convention: dh, theta_off: 3.14159265359, s: 0.10915, alpha: 1.570796326795, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832], joint: wrist_1_joint}  # arm.4: wrist_1_joint (to the axis of wrist_2_joint)
    - {convention: dh, theta_off: 3.14159265359, s: 0.09465, alpha: 1.570796326795, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832], joint: wrist_2_joint}  # arm.5: wrist_2_joint (to the axis of wrist_3_joint)
    - {convention: dh, s: 0.1023, a: 0.1, free: [theta_off, s, a], limits: [-6.2832, 6.2832], joint: wrist_3_joint}  # arm.6: wrist_3_joint (to the tracked point on ee_link)
  cameras:
    left:  {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240, free: [f, aspect, u_off, v_off],
            pose: {position: [1.6, 0.3, 0.8], look_at: [0.35, 0.0, 0.3]}}
    right: {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240, free: [f, aspect, u_off, v_off],
            pose: {position: [1.6, -0.3, 0.8], look_at: [0.35, 0.0, 0.3]}}

data:
  simulate:
    truth:
      left.pose: {position: [1.63, 0.27, 0.84], look_at: [0.33, 0.03, 0.27]}
      right.pose: {position: [1.57, -0.33, 0.77], look_at: [0.37, -0.02, 0.33]}
      left.f: 612
      left.u_off: -326
      left.v_off: -235
      right.f: 589
      right.u_off: -314
      right.v_off: -247
      arm.1.a: -0.000256
      arm.1.alpha: 1.571308
      arm.2.theta_off: 3.141367
      arm.2.alpha: -0.000315
      arm.2.beta: -0.000930
      arm.3.theta_off: -0.000213
      arm.3.a: 0.393362
      arm.3.alpha: 0.000424
      arm.3.beta: 0.001037
      arm.4.theta_off: 3.141842
      arm.4.s: 0.109545
      arm.4.a: 0.000185
      arm.4.alpha: 1.569130
      arm.5.theta_off: 3.142448
      arm.5.s: 0.095156
      arm.5.a: 0.000499
      arm.5.alpha: 1.569105
      arm.6.theta_off: -0.001744
      arm.6.s: 0.101410
      arm.6.a: 0.099532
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
