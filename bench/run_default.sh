#!/usr/bin/env bash
# `autocal run` with no argument (samples/default.yaml: simulate → track →
# check → calibrate → validate → report), timed against the README's budget of
# 60 s; then the same command again, which reuses the finished stages.
# Usage: bench/run_default.sh [BUILD_DIR=build]
set -euo pipefail
build="${1:-build}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
time_of() { local t0 t1; t0=$(date +%s%N); "$@" > "$out/log.txt" 2>&1; t1=$(date +%s%N); echo $(( (t1 - t0) / 1000000 )); }
first=$(time_of "$build/app/autocal" run --fresh --out "$out/run")
grep -E "^status:|^validation:|^held-out" "$out/log.txt"
again=$(time_of "$build/app/autocal" run --out "$out/run")
awk -v a="$first" -v b="$again" 'BEGIN {
  printf "autocal run (default experiment, fresh): %.1f s = %.2f of the 60 s budget\n", a / 1000, a / 60000
  printf "autocal run again (stages reused):       %.1f s = %.3f of the fresh run\n", b / 1000, b / a }' 
