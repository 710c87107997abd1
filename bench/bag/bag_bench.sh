#!/usr/bin/env bash
# Reading a bag must not be the slow part (docs/PERFORMANCE.md, "Bags").
#
#   [PAIRS=N] [EVERY_FRAME=0] bench/bag/bag_bench.sh RECORDING_FOLDER [AUTOCAL]
#
# RECORDING_FOLDER is what `autocal simulate samples/default.yaml --out DIR`
# writes. The bench makes the recording's bags: by `autocal bag write` a
# ROS 1 bag, a .db3 and an MCAP file (zstd chunks); and ROS 2 bags by other
# people's writers (tests/bag/gen: MCAP with
# zstd and with lz4 chunks by @mcap/core, a .db3 by Python's sqlite3, the
# messages CDR-encoded by @foxglove/rosmsg2-serialization; it needs
# `npm install` there once). Then, each against the videos in the same
# script, pair by pair: `autocal track` on the bag (and the samples compared
# with the videos' byte for byte), and the decoding alone: every frame of
# both cameras decoded grey, by ffmpeg from the videos and by autocal from
# the bag (`autocal bag info` reads only the index, so the decode is timed
# with a track that examines every frame: tracker.settle_time 0). Each pair
# runs the bag's command, then the videos', timed by the clock (wall) and
# by /usr/bin/time (CPU, user + system), after one warm-up pair; PAIRS of
# them (7 unless set). EVERY_FRAME=0 times `track` only.
set -euo pipefail
rec=$(cd "$1" && pwd)
autocal=$(realpath "${2:-$(dirname "$0")/../../build/app/autocal}")
gen=$(cd "$(dirname "$0")/../../tests/bag/gen" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

"$autocal" bag write "$rec/recording.yaml" --out "$work/ros1.bag" > /dev/null
"$autocal" bag write "$rec/recording.yaml" --out "$work/autocal_db3.db3" > /dev/null
"$autocal" bag write "$rec/recording.yaml" --out "$work/autocal_mcap.mcap" > /dev/null
node "$gen/recording_to_ros2.mjs" "$rec" "$work/ros2" > /dev/null
/usr/bin/python3 "$gen/write_db3.py" --stream "$work/ros2.stream" "$work/ros2.db3"
rm -f "$work/ros2.stream"
for b in ros2_zstd.mcap ros2_lz4.mcap ros2.db3; do
  sed "s|bag: ros1.bag|bag: $b|" ros1.yaml > "${b%.*}_${b##*.}.yaml"
done

"$autocal" track "$rec/recording.yaml" --out videos.csv > /dev/null
for c in ros1 autocal_db3 autocal_mcap ros2_zstd_mcap ros2_lz4_mcap ros2_db3; do
  "$autocal" track "$c.yaml" --out "$c.csv" > /dev/null
  if cmp -s videos.csv "$c.csv"; then echo "$c: the same samples as the videos"; else echo "$c: samples DIFFER"; fi
done

pairs=${PAIRS:-7}
time_pair() {  # label, command A, command B: median wall and CPU times and the ratios A/B over $pairs pairs
  local label=$1 a=$2 b=$3 ta=() tb=() ca=() cb=()
  for i in $(seq 0 "$pairs"); do
    local s=$(date +%s.%N)
    /usr/bin/time -f '%U %S' -o cpu_a sh -c "$a" > /dev/null 2>&1 || true
    local m=$(date +%s.%N)
    /usr/bin/time -f '%U %S' -o cpu_b sh -c "$b" > /dev/null 2>&1 || true
    local e=$(date +%s.%N)
    [ "$i" -eq 0 ] && continue   # warm-up
    ta+=("$(echo "$m - $s" | bc)"); tb+=("$(echo "$e - $m" | bc)")
    ca+=("$(awk 'END {print $1 + $2}' cpu_a)"); cb+=("$(awk 'END {print $1 + $2}' cpu_b)")  # the last line: a failed command's status comes first
  done
  /usr/bin/python3 - "$label" "${ta[*]}" "${tb[*]}" "${ca[*]}" "${cb[*]}" <<'PY'
import statistics, sys
label = sys.argv[1]
a, b, ca, cb = ([float(x) for x in arg.split()] for arg in sys.argv[2:6])
r = [x / y for x, y in zip(a, b)]
rc = [x / y for x, y in zip(ca, cb)]
print(f"{label}: wall {statistics.median(a):.3f} s against {statistics.median(b):.3f} s, ratio median {statistics.median(r):.3f} "
      f"(min {min(r):.3f}, max {max(r):.3f}); CPU {statistics.median(ca):.2f} s against {statistics.median(cb):.2f} s, "
      f"ratio median {statistics.median(rc):.3f}")
PY
}

for c in ros1 autocal_db3 autocal_mcap ros2_zstd_mcap ros2_lz4_mcap ros2_db3; do
  time_pair "track $c bag / videos" "'$autocal' track $c.yaml --out t.csv" "'$autocal' track '$rec/recording.yaml' --out t.csv"
done
# Every frame decoded: autocal tracking with every frame examined, against ffmpeg decoding both videos grey
# (EVERY_FRAME=0 leaves this out).
[ "${EVERY_FRAME:-1}" = 0 ] && exit 0
for c in ros1 autocal_db3 autocal_mcap ros2_zstd_mcap ros2_lz4_mcap ros2_db3; do
  sed -e 's/^  settle_time: .*/  settle_time: 0.001/' -e 's/^  settle_margin: .*/  settle_margin: 0/' \
      -e 's/^  settle_tolerance: .*/  settle_tolerance: 10/' $c.yaml > all_$c.yaml
  time_pair "every frame: $c bag (autocal) / videos (ffmpeg)" "'$autocal' track all_$c.yaml --out t.csv" \
    "ffmpeg -loglevel error -threads 1 -i '$rec/left.avi' -f rawvideo -pix_fmt gray -y /dev/null && ffmpeg -loglevel error -threads 1 -i '$rec/right.avi' -f rawvideo -pix_fmt gray -y /dev/null"
done
