#!/usr/bin/python3
# Tracked tips against a rendered recording's truth: each sample of a
# samples CSV (`autocal track`, or a run's samples.csv) against the row of
# its configuration in the recording's truth_samples.csv, both cameras'
# image distances pooled. Prints the count, median, 90th and 99th
# percentiles and largest error in pixels.
# Usage: bench/track_error.py RECORDING/truth_samples.csv SAMPLES.csv [MORE.csv …]
import csv
import math
import sys

if len(sys.argv) < 3:
    sys.exit("usage: bench/track_error.py TRUTH_SAMPLES.csv SAMPLES.csv [MORE.csv ...]")
truth = {row['configuration']: row for row in csv.DictReader(open(sys.argv[1]))}
for path in sys.argv[2:]:
    samples = list(csv.DictReader(line for line in open(path) if not line.startswith('#')))
    errors = []
    for row in samples:
        t = truth.get(row['configuration'])
        if t is None:
            sys.exit("%s: configuration %s is not in %s" % (path, row['configuration'], sys.argv[1]))
        for cam in ('left', 'right'):
            errors.append(math.hypot(float(row['u_' + cam]) - float(t['u_' + cam]),
                                     float(row['v_' + cam]) - float(t['v_' + cam])))
    if not errors:
        print('%s: no samples' % path)
        continue
    errors.sort()
    p99 = errors[min(len(errors) - 1, int(math.ceil(0.99 * len(errors))) - 1)]
    print('%s: %d samples, error median %.3f px, 90%% %.3f, 99%% %.3f, max %.3f' %
          (path, len(samples), errors[len(errors) // 2], errors[int(0.9 * len(errors))], p99, errors[-1]))
