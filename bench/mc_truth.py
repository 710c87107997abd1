#!/usr/bin/python3
# Calibrations of one true rig from several draws of its recording's noise
# against that truth: per free parameter, the mean error over the reported
# std (RMS over the draws) and the empirical std of the estimates over that
# reported std. An honest std has the ratio near 1 and a mean error near 0
# (with 20 draws, the ratio itself scatters by about 16 % and the mean error
# by 0.22 std). Prints every parameter, worst mean error first, then a summary.
# Usage: bench/mc_truth.py TRUTH.yaml RESULT.yaml [RESULT.yaml …]
import math
import os
import statistics
import sys

import yaml

if len(sys.argv) < 4:
    sys.exit("usage: bench/mc_truth.py TRUTH.yaml RESULT.yaml RESULT.yaml [...] (two results at least)")
truth = yaml.safe_load(open(sys.argv[1]))['parameters']
runs = []
for path in sys.argv[2:]:
    if not os.path.exists(path):
        print("missing (the run failed?): %s" % path)
        continue
    runs.append(yaml.safe_load(open(path))['parameters'])
if len(runs) < 2:
    sys.exit("fewer than two results to compare")
rows = []
for name, p in runs[0].items():
    if not p.get('free') or name not in truth:  # the tip shifts: no rendered truth (bench/vs_truth.py)
        continue
    errors, stds = [], []
    for r in runs:
        q = r.get(name, {})
        if isinstance(q.get('std'), float) and q['std'] > 0:
            errors.append(float(q['value']) - float(truth[name]['value']))
            stds.append(q['std'])
    if len(errors) < 2:
        continue
    reported = math.sqrt(sum(s * s for s in stds) / len(stds))
    rows.append((abs(statistics.mean(errors)) / reported, statistics.stdev(errors) / reported, name,
                 statistics.mean(errors) / reported))
rows.sort(reverse=True)
print("%-20s %12s %14s" % ("parameter", "mean error", "empirical std"))
print("%-20s %12s %14s" % ("", "(std)", "/ reported"))
for _, ratio, name, mean in rows:
    print("%-20s %+12.2f %14.2f" % (name, mean, ratio))
ratios = [r for _, r, _, _ in rows]
within = sum(0.8 <= r <= 1.25 for r in ratios)
biased = sum(m > 0.5 for m, _, _, _ in rows)
print("draws: %d; parameters: %d; empirical/reported std: median %.2f (%.2f to %.2f), %d within 0.8-1.25; "
      "mean error over 0.5 std: %d (worst %s %.2f)" %
      (len(runs), len(rows), statistics.median(ratios), min(ratios), max(ratios), within, biased, rows[0][2],
       rows[0][3]))
