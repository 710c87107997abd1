#!/usr/bin/python3
# A calibration against the truth it was simulated from: each free
# parameter's |estimate − truth| over its reported std, from a result.yaml
# (`autocal run`) and the recording's truth.yaml (`autocal simulate`).
# Prints the worst four and how many pass 3 std. A parameter the truth does
# not have (the tracker's tip shifts, solver.tip_shift: what the images did
# to the tips, not the rig) is left out.
# Usage: bench/vs_truth.py RUN/result.yaml RECORDING/truth.yaml
import sys

import yaml

if len(sys.argv) != 3:
    sys.exit("usage: bench/vs_truth.py RUN/result.yaml RECORDING/truth.yaml")
result = yaml.safe_load(open(sys.argv[1]))['parameters']
truth = yaml.safe_load(open(sys.argv[2]))['parameters']
z = []
for name, p in result.items():
    if not p.get('free') or not isinstance(p.get('std'), float) or not p['std'] > 0 or name not in truth:
        continue
    z.append((abs(float(p['value']) - float(truth[name]['value'])) / p['std'], name))
z.sort(reverse=True)
print("worst: %s; over 3 std: %d of %d" % (", ".join("%s %.2f std" % (n, e) for e, n in z[:4]),
                                          sum(e > 3 for e, _ in z), len(z)))
