autocal_result: 2
name: default
status: converged
usable: true
message: "The true rig of a simuleted recording."
residual: image
unit: m
residual_unit: px
image_unit: px
iterations: 0
accepted_steps: 0
initial_cost: 0
final_cost: 0
num_residuals: 0
rms: 0
sigma: 0
num_image_residuals: 0
image_rms: ~
image_sigma: ~
rig:
  arm:
    - {convention: hayati, theta_off: 1.571662, a: 1.300804, alpha: -0.001978, beta: -0.000147, free: [theta_off, a, alpha, beta]}
    - {convention: dh, theta_off: 0.000568, s: -0.299027, a: 0.000427, alpha: 1.57004, free: [theta_off, s, a, alpha], limits: [-2.7925, 2.7925]}
    - {convention: hayati, theta_off: 0.000262, a: 0.4318, alpha: -0.001697, beta: -0.000209, free: [theta_off, alpha, beta], limits: [-0.7854, 3.927]}
    - {convention: dh, theta_off: 9e-06, s: 0.150137, a: 0.018971, alpha: -1.569419, free: [theta_off, s, a, alpha], limits: [-3.927, 0.7854]}
    - {convention: dh, theta_off: 0.001414, s: 0.430055, a: 0.001181, alpha: 1.571368, free: [theta_off, s, a, alpha], limits: [-1.9199, 2.9671]}
    - {convention: dh, theta_off: -0.000597, s: 0.000188, a: -0.001385, alpha: -1.570059, free: [theta_off, s, a, alpha], limits: [-1.7453, 1.7453]}
    - {convention: dh, theta_off: 0.002284, s: 0.001356, a: 0.09971, free: [theta_off, s, a], limits: [-4.6426, 4.6426]}
  head:
    - {convention: dh, theta_off: -0.003757, s: 0.030412, a: -0.000397, alpha: -1.57083, free: [theta_off, s, a, alpha]}
    - {convention: hayati, theta_off: -0.000687, a: -0.248924, alpha: -0.000289, beta: 0.001067, free: [theta_off, a, alpha, beta], limits: [-0.4, 0.2]}
    - {convention: dh, theta_off: 0.001113, s: -0.001093, a: -0.000198, alpha: 1.570692, free: [theta_off, s, a, alpha], limits: [-0.4, 0.2]}
    - {convention: dh, theta_off: -0.000231, s: -0.030922, free: [theta_off, s]}
  cameras:
    left: {dimensions: 2, width: 640, height: 480, f: 594.65607, aspect: 1.000947, u_off: -325.042405, v_off: -243.012849, k1: -0.241159, k2: 0.107939, free: [f, aspect, u_off, v_off, k1, k2]}
    right: {dimensions: 2, width: 640, height: 480, f: 600.007493, aspect: 0.997292, u_off: -331.131208, v_off: -239.372028, k1: -0.250567, k2: 0.110422, free: [f, aspect, u_off, v_off, k1, k2]}
  tip_radius: 0.008
parameters:
  arm.0.theta_off: {value: 1.571662, std: ~, free: true}
  arm.0.a: {value: 1.300804, std:true}
  arm.6.theta_off: {value: 0.002284, std: ~, free: true}
  arm.6.s: {value: 0.001356, std: ~, free: true}
  arm.6.a: {value: 0.09971, std: ~, free: true}
  arm.6.alpha: {value: 0, std: ~, free: false}
  head.0.theta_off: {value: -0.003757, std: ~, free: true}
  head.0.s: {value: 0.030412, std: ~, free: true}
  head.0.a: {value: -0.000397, std: ~, free: true}
  head.0.alpha: {value: -1.57083, std: ~, free: true}
  head.1.theta_off: {value: -0.000687, std: ~, free: true}
  head.1.a: {value: -0.248924, std: ~, free: true}
  head.1.alpha: {value: -0.000289, std: ~, free: true}
  head.1.beta: {value: 0.001067, std: ~, free: true}
  head.2.theta_off: {value: 0.001113, std: ~, free: true}
  head.2.s: {value: -0.001093, std: ~, free: true}
  head.2.a: {value: -0.000198, std: ~, free: true}
  head.2.alpha: {value: 1.570692, std: ~, free: true}
  head.3.theta_off: {value: -0.000231, std: ~, free: true}
  head.3.s: {value: -0.030922, std: ~, free: true}
  head.3.a: {value: 0, std: ~, fr ~, free: true}
  arm.0.alpha: {value: -0.001978, std: ~, free: true}
  arm.0.beta: {value: -0.000147, std: ~, free: true}
  arm.1.theta_off: {value: 0.000568, std: ~, free: true}
  arm.1.s: {value: -0.299027, std: ~, free: true}
  arm.1.a: {value: 0.000427, std: ~, free: true}
  arm.1.alpha: {value: 1.57004, std: ~, free: true}
  arm.2.theta_off: {value: 0.000262, std: ~, free: true}
  arm.2.a: {value: 0.4318, std: ~, free: false}
  arm.2.alpha: {value: -0.001697, std: ~, free: true}
  arm.2.beta: {value: -0.000209, std: ~, free: true}
  arm.3.theta_off: {value: 9e-06, std: ~, free: true}
  arm.3.s: {value: 0.150137, std: ~, free: true}
  arm.3.a: {value: 0.018971, std: ~, free: true}
  arm.3.alpha: {value: -1.569419, std: ~, free: true}
  arm.4.theta_off: {value: 0.001414, std: ~, free: true}
  arm.4.s: {value: 0.430055, std: ~, free: true}
  arm.4.a: {value: 0.001181, std: ~, free: true}
  arm.4.alpha: {value: 1.571368, std: ~, free: true}
  arm.5.theta_off: {value: -0.000597, std: ~, free: true}
  arm.5.s: {value: 0.000188, std: ~, free: true}
  arm.5.a: {value: -0.001385, std: ~, free: true}
  arm.5.alpha: {value: -1.570059, std: ~, free: true}
  arm.6.theta_off: {value: 0.002284, std: ~, free: true}
  arm.6.s: {value: 0.001356, std: ~, free: true}
  arm.6.a: {value: 0.09971, std: ~, free: true}
  arm.6.alpha: {value: 0, std: ~, free: false}
  head.0.theta_off: {value: -0.003757, std: ~, free: true}
  head.0.s: {value: 0.030412, std: ~, free: true}
  head.0.a: {value: -0.000397, std: ~, free: true}
  head.0.alpha: {value: -1.57083, std: ~, free: true}
  head.1.theta_off: {value: -0.000687, std: ~, free: true}
  head.1.a: {value: -0.248924, std: ~, free: true}
  head.1.alpha: {value: -0.000289, std: ~, free: true}
  head.1.beta: {value: 0.001067, std: ~, free: true}
  head.2.theta_off: {value: 0.001113, std: ~, free: true}
  head.2.s: {value: -0.001093, std: ~, free: true}
  head.2.a: {value: -0.000198, std: ~, free: true}
  head.2.alpha: {value: 1.570692, std: ~, free: true}
  head.3.theta_off: {value: -0.000231, std: ~, free: true}
  head.3.s: {value: -0.030922, std: ~, free: true}
  head.3.a: {value: 0, std: ~, free: false}
  head.3.alpha: {value: 0, std: ~, free: false}
  left.f: {value: 594.65607, std: ~, free: true}
  left.aspect: {value: 1.000947, std: ~, free: true}
  left.u_off: {value: -325.042405, std: ~, free: true}
  left.v_off: {value: -243.012849, std: ~, free: true}
  left.k1: {value: -0.241159, std: ~, free: true}
  left.k2: {value: 0.107939, std: ~, free: true}
  left.p1: {value: 0, std: ~, free: false}
  left.p2: {value: 0, std: ~, free: false}
  left.k3: {value: 0, std: ~, free: false}
  right.f: {value: 600.007493, std: ~, free: true}
  right.aspect: {value: 0.997292, std: ~, free: true}
  right.u_off: {value: -331.131208, std: ~, free: true}
  right.v_off: {value: -239.372028, std: ~, free: true}
  right.k1: {value: -0.250567, std: ~, free: true}
  right.k2: {value: 0.110422, std: ~, free: true}
  right.p1: {value: 0, std: ~, free: false}
  right.p2: {value: 0, std: ~, free: false}
  right.k3: {value: 0, std: ~, free: false}
loss: {kind: none, scale: 0}
rejected:
  []
correlations:
  []
cost_history: []
