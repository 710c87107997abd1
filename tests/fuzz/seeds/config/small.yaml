rig:
  arm: [{a: 1, free: [a]}, {a: 1, free: [a]}]
  head: [{s: 0.1, alpha: pi/2}, {a: 0.4, free: [a]}, {alpha: -pi/2}, {s: 0.1}]
  cameras: {left: {dimensions: 1, f: 0.05, free: [f]}, right: {dimensions: 1, f: 0.05}}
data: {samples: s.csv}
solver: {loss: huber, loss_scale: 0.5}
