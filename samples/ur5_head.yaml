# A UR5-like arm (samples/urdf/ur5.urdf, the published UR5 kinematics, joints
# 2, 3 and 4 parallel) in front of a verging stereo head that looks along the
# base's −y: the default rig's head turned by π about its pan axis, the robot
# 1.3 m in front of it and 0.97 m below. Its arm is `autocal import urdf
# samples/urdf/ur5.urdf --base base_link --tip ee_link --tip-offset 0.02,0.1,0`
# with the base link freed (a head with camera axes: docs/CONFIG.md), a pointer
# 0.1 m off the flange's axis. Random configurations over the joints' whole
# range, held per head pose, are what a user without a plan records: many tips
# are hidden by a link or leave the images, which the tracker must reject.
# The tracker tests render and track it (tests/tracker/track_test.cc).
autocal: 1
name: ur5_head
unit: m

rig:
  arm:
    - {convention: hayati, theta_off: 3*pi/2, a: 1.3, free: [theta_off, a, alpha, beta]}   # arm.0: the robot 1.3 m along the head's −y
    - {convention: dh, theta_off: 3.14159265359, s: -0.880841, alpha: 1.570796326795, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832], joint: shoulder_pan_joint}  # arm.1: shoulder_pan_joint; s: 0.089159 − 0.97 (the base 0.97 m below the head)
    - {convention: hayati, theta_off: 3.14159265359, a: 0.425, free: [theta_off, alpha, beta], limits: [-6.2832, 6.2832], joint: shoulder_lift_joint}  # arm.2: shoulder_lift_joint (to the axis of elbow_joint, parallel: Hayati); a fixed: sets the unit
    - {convention: hayati, a: 0.39225, free: [theta_off, a, alpha, beta], limits: [-3.1416, 3.1416], joint: elbow_joint}  # arm.3: elbow_joint (to the axis of wrist_1_joint, parallel: Hayati)
    - {convention: dh, theta_off: 3.14159265359, s: 0.10915, alpha: 1.570796326795, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832], joint: wrist_1_joint}  # arm.4: wrist_1_joint (to the axis of wrist_2_joint)
    - {convention: dh, theta_off: 3.14159265359, s: 0.09465, alpha: 1.570796326795, free: [theta_off, s, a, alpha], limits: [-6.2832, 6.2832], joint: wrist_2_joint}  # arm.5: wrist_2_joint (to the axis of wrist_3_joint)
    - {convention: dh, s: 0.1023, a: 0.1, free: [theta_off, s, a], limits: [-6.2832, 6.2832], joint: wrist_3_joint}  # arm.6: wrist_3_joint (to the tracked point on ee_link)
  head:
    - {convention: dh, s: 0.03, alpha: -pi/2, free: [theta_off, s, a, alpha]}
    - {convention: hayati, theta_off: -pi, a: 0.25, limits: [-0.4, 0.2], free: [theta_off, a, alpha, beta]}
    - {convention: dh, theta_off: pi, alpha: pi/2, limits: [-0.4, 0.2], free: [theta_off, s, a, alpha]}
    - {convention: dh, s: -0.03, free: [theta_off, s]}
  cameras:
    left:  {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240,
            k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]}
    right: {dimensions: 2, width: 640, height: 480, f: 600, u_off: -320, v_off: -240,
            k1: -0.25, k2: 0.1, free: [f, aspect, u_off, v_off, k1, k2]}

data:
  simulate:
    truth:                         # the default rig's head errors, turned with the head
      arm.0.theta_off: 4.713255
      arm.0.a: 1.300804
      arm.0.alpha: -0.001978
      arm.0.beta: -0.000147
      arm.1.s: -0.881870
      arm.1.a: 0.000427
      arm.3.a: 0.393362
      arm.4.s: 0.109545
      arm.6.a: 0.099710
      arm.6.s: 0.101356
      head.0.theta_off: -0.003757
      head.0.s: 0.030412
      head.0.a: -0.000397
      head.0.alpha: -1.570830
      head.1.theta_off: -3.142280
      head.1.a: 0.248924
      head.1.alpha: 0.000289
      head.1.beta: -0.001067
      head.2.theta_off: 3.142706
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
    random:                        # the whole joint range, 6 configurations per head pose
      count: 24
      seed: 4
      margin: 20
      head_hold: 6
      ranges: {joint_1: [-6.2832, 6.2832], joint_2: [-6.2832, 6.2832], joint_3: [-3.1416, 3.1416],
               joint_4: [-6.2832, 6.2832], joint_5: [-6.2832, 6.2832], joint_6: [-6.2832, 6.2832],
               cam_right: [-0.4, 0.2], cam_left: [-0.4, 0.2]}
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

solver:
  residual: image
  loss: huber
  loss_scale: 0.03

validation:
  folds: 5
