autocal_result: 1
name: paper_planar
status: converged
usable: true
message: "Converged: the parameter step fell below the tolerance after 45 iterations (final cost 2.49167e-32)."
residual: image
unit: m
residual_unit: image units
image_unit: image units
iterations: 46
initial_cost: 0.15113429593523614
final_cost: 2.4916718655509864e-32
num_residuals: 162
rms: 1.753892273093904e-17
sigma: 1.8226983168006663e-17
num_image_residuals: 162
image_rms: 1.753892273093904e-17
image_sigma: 1.8226983168006663e-17
conventions:
  arm.0: dh
  arm.1: dh
  arm.2: dh
  head.0: dh
  head.1: dh
  head.2: dh
  head.3: dh
cameras:
  left: {dimensions: 1}
  right: {dimensions: 1}
parameters:
  arm.0.theta_off: {value: -0.7999999999997426, std: 1.838894435238792e-13, free: true}
  arm.0.s: {value: 0, std: ~, free: false}
  arm.0.a: {value: 0.9999999999999664, std: 2.592480887226503e-14, free: true}
  arm.0.alpha: {value: 0, std: ~, free: false}
  arm.1.theta_off: {value: -2.1344105218415279e-13, std: 5.756891888204025e-14, free: true}
  arm.1.s: {value: 0, std: ~, free: false}
  arm.1.a: {value: 0.9999999999999765, std: 2.6191013152165858e-14, free: true}
  arm.1.alpha: {value: 0, std: ~, free: false}
  arm.2.theta_off: {value: 4.054439922979434e-14, std: 1.7705212354653856e-14, free: true}
  arm.2.s: {value: 0, std: ~, free: false}
  arm.2.a: {value: 0.9999999999999704, std: 2.5870375297915157e-14, free: true}
  arm.2.alpha: {value: 0, std: ~, free: false}
  head.0.theta_off: {value: 0, std: ~, free: false}
  head.0.s: {value: 0.1, std: ~, free: false}
  head.0.a: {value: 0, std: ~, free: false}
  head.0.alpha: {value: 1.5707963267948966, std: ~, free: false}
  head.1.theta_off: {value: -1.0807279175318737e-13, std: 1.353276513449282e-13, free: true}
  head.1.s: {value: 0, std: ~, free: false}
  head.1.a: {value: 0.35999999999993576, std: 4.5031799432199254e-14, free: true}
  head.1.alpha: {value: 0, std: ~, free: false}
  head.2.theta_off: {value: 1.3063237131897234e-13, std: 1.567701484684966e-13, free: true}
  head.2.s: {value: 0, std: ~, free: false}
  head.2.a: {value: 0, std: ~, free: false}
  head.2.alpha: {value: -1.5707963267948966, std: ~, free: false}
  head.3.theta_off: {value: 0, std: ~, free: false}
  head.3.s: {value: 0.09999999999999859, std: 2.8523870719272767e-15, free: true}
  head.3.a: {value: 0, std: ~, free: false}
  head.3.alpha: {value: 0, std: ~, free: false}
  left.f: {value: 0.05000000000000021, std: 9.835740454932984e-17, free: true}
  left.aspect: {value: 1, std: ~, free: false}
  left.u_off: {value: 0, std: ~, free: false}
  left.v_off: {value: 0, std: ~, free: false}
  left.k1: {value: 0, std: ~, free: false}
  left.k2: {value: 0, std: ~, free: false}
  left.p1: {value: 0, std: ~, free: false}
  left.p2: {value: 0, std: ~, free: false}
  left.k3: {value: 0, std: ~, free: false}
  right.f: {value: 0.05000000000000001, std: 3.107828146750523e-17, free: true}
  right.aspect: {value: 1, std: ~, free: false}
  right.u_off: {value: 0, std: ~, free: false}
  right.v_off: {value: 0, std: ~, free: false}
  right.k1: {value: 0, std: ~, free: false}
  right.k2: {value: 0, std: ~, free: false}
  right.p1: {value: 0, std: ~, free: false}
  right.p2: {value: 0, std: ~, free: false}
  right.k3: {value: 0, std: ~, free: false}
loss: {kind: none, scale: 1}
rejected:
  []
correlations:
  - {a: head.1.theta_off, b: head.2.theta_off, rho: -0.99991012743557628}
  - {a: arm.1.a, b: arm.2.a, rho: 0.99880607570443869}
  - {a: arm.0.a, b: arm.2.a, rho: 0.99677241810835737}
  - {a: arm.0.a, b: arm.1.a, rho: 0.99561609410403107}
  - {a: arm.0.theta_off, b: head.2.theta_off, rho: 0.99006547191281247}
  - {a: arm.0.theta_off, b: head.1.theta_off, rho: -0.98864679858813032}
  - {a: arm.0.theta_off, b: head.1.a, rho: -0.97667335838159774}
  - {a: head.1.theta_off, b: head.1.a, rho: 0.97554498908055365}
  - {a: head.1.a, b: head.2.theta_off, rho: -0.97519293027634313}
  - {a: arm.1.a, b: right.f, rho: -0.95401856764431614}
  - {a: arm.2.a, b: right.f, rho: -0.95367635636492964}
  - {a: arm.0.a, b: right.f, rho: -0.95093540815946564}
  - {a: arm.1.a, b: head.3.s, rho: 0.91669337952137986}
  - {a: arm.2.a, b: head.3.s, rho: 0.91580689311687802}
tip_uncertainty: {median: 4.7524258682475958e-13, p95: 4.7712553533018354e-13, max: 4.7712553533018354e-13}
cost_history: [0.15113429593523614, 0.0028411673439251179, 2.9274354022918543e-05, 6.3819073195045898e-07, 1.5442878926358987e-07, 4.653377518882874e-09, 3.7292046365903165e-10, 1.7273837391196133e-10, 1.04694351156436e-10, 7.1712694209419534e-11, 5.9485675487582967e-11, 5.2728887176394584e-11, 4.7319516511812398e-11, 4.2307149642440223e-11, 3.7641622339771718e-11, 3.3268806520231918e-11, 2.9228209433799265e-11, 2.5508397717375979e-11, 2.2114440415285632e-11, 1.9033188550227047e-11, 1.6255048935829111e-11, 1.3764670286971195e-11, 1.1547514062628333e-11, 9.5872494351441186e-12, 7.8677927539068079e-12, 6.3725443450861286e-12, 5.0850561103727895e-12, 3.988797219496572e-12, 3.0673919619484267e-12, 2.3045526918308671e-12, 1.6841825747209411e-12, 1.1903728270797481e-12, 8.0747065995749557e-13, 5.2011334569789594e-13, 3.1330424098379778e-13, 1.7248840473918558e-13, 8.3670504467551884e-14, 3.3571715640219836e-14, 9.8746526698408725e-15, 1.6341027420966497e-15, 7.7164893557448741e-17, 2.9663819139707992e-19, 1.3607486501903285e-22, 1.0247806566815751e-26, 1.4343363260823939e-31, 2.4916718655509864e-32]
