#!/usr/bin/env bash
# `autocal track` on a recording against decoding its two videos with the
# ffmpeg command line (one thread per stream, both at once, frames decoded and
# discarded: `-f null`), alternating ROUNDS times; medians of the wall times and
# the rate ratio decode/track (1.0: tracking as fast as bare decoding). Also
# timed: every frame of both videos decoded grey by the tracker's own frame
# source (`autocal_bench_track decode`), which is what tracking pays for
# decoding when it looks at every frame; `autocal track` decodes only the
# frames it learns from or examines.
# Needs ffmpeg (Debian: apt-get install ffmpeg); not part of dev.sh.
# Usage: bench/track_vs_ffmpeg.sh [RECORDING=autocal-out/default/recording] [ROUNDS=7] [BUILD_DIR=build]
set -euo pipefail
rec="${1:-autocal-out/default/recording}"
rounds="${2:-7}"
build="$(cd "${3:-build}" && pwd)"
command -v ffmpeg > /dev/null || { echo "ffmpeg is not installed (apt-get install ffmpeg)" >&2; exit 2; }
[ -f "$rec/recording.yaml" ] || { echo "$rec/recording.yaml: no recording there (run ./dev.sh run first)" >&2; exit 2; }
cd "$rec"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
ms() { local t0 t1; t0=$(date +%s%N); "$@" > /dev/null 2>&1; t1=$(date +%s%N); echo $(( (t1 - t0) / 1000000 )); }
decode() {
  ffmpeg -v error -threads 1 -i left.avi -f null - &
  ffmpeg -v error -threads 1 -i right.avi -f null - &
  wait
}
track() { "$build/app/autocal" track recording.yaml --out "$out/samples.csv"; }
every() { "$build/bench/autocal_bench_track" decode left.avi right.avi; }
[ -x "$build/bench/autocal_bench_track" ] || { echo "$build/bench/autocal_bench_track: not built" >&2; exit 2; }
decode > /dev/null 2>&1; track > /dev/null 2>&1; every > /dev/null 2>&1  # warm the caches
for ((i = 0; i < rounds; ++i)); do
  ms decode >> "$out/decode.txt"
  ms track >> "$out/track.txt"
  ms every >> "$out/every.txt"
done
median() { sort -n "$1" | awk -v n="$rounds" 'NR == int((n + 1) / 2) { print }'; }
md=$(median "$out/decode.txt")
mt=$(median "$out/track.txt")
me=$(median "$out/every.txt")
awk -v d="$md" -v t="$mt" -v e="$me" -v n="$rounds" 'BEGIN {
  printf "ffmpeg decode, both streams:       %.2f s (median of %d)\n", d / 1000, n
  printf "autocal track:                     %.2f s   rate ratio decode/track: %.2f\n", t / 1000, d / t
  printf "tracker source, every frame grey:  %.2f s   rate ratio: %.2f\n", e / 1000, d / e }'
