#!/usr/bin/python3
# The tracked tips' error split along the pointer and across it, per camera:
# the pointer's direction in each image is where the tip moves when the
# pointer shortens (TRUTH.csv and SHORT.csv: `autocal predict --truth` of
# the recording's config, and of it with the pointer's length cut). A tracker
# that the link beside the tip pulls has a mean error along it, toward the
# wrist (+) or away from it (−), which the pointer's length absorbs.
# Usage: bench/along_pointer.py TRUTH_SAMPLES.csv TRUTH.csv SHORT.csv TRACKED.csv
import csv
import statistics
import sys

if len(sys.argv) != 5:
    sys.exit("usage: bench/along_pointer.py RECORDING/truth_samples.csv TRUTH.csv SHORT.csv RUN/samples.csv")
rows = [list(csv.DictReader(open(p))) for p in sys.argv[1:5]]
truth, full, short, tracked = rows
by_configuration = {int(t['configuration']): (t, a, b) for t, a, b in zip(truth, full, short)}
out = []
for cam in ('left', 'right'):
    u, v = 'u_' + cam, 'v_' + cam
    along, across = [], []
    for s in tracked:
        t, a, b = by_configuration[int(s['configuration'])]
        du, dv = float(b[u]) - float(a[u]), float(b[v]) - float(a[v])
        norm = (du * du + dv * dv) ** 0.5
        if not norm > 0:
            continue
        eu, ev = float(s[u]) - float(t[u]), float(s[v]) - float(t[v])
        along.append((eu * du + ev * dv) / norm)
        across.append((ev * du - eu * dv) / norm)
    out.append("%s along %+.4f px (median %+.4f, sd %.4f), across sd %.4f" %
               (cam, statistics.mean(along), statistics.median(along), statistics.stdev(along),
                statistics.stdev(across)))
print("; ".join(out))
