#!/usr/bin/env bash
# A variant of bench/rendered_mc.sh's moving-arm runs on draws it has
# already rendered: each draw's recording is tracked again with one key of
# tracker.motion set to VALUE, and calibrated; the settled-only runs, the
# renders and the plans are the source's (linked, not copied). Then
# rendered_mc.sh's summary over the new runs, so that a variant and the
# source compare draw for draw (docs/ACCURACY.md, "Frames kept that the
# tracker now drops"). About 10 min for 72 draws on a 2-core machine.
# Usage: bench/rendered_mc_variant.sh SOURCE KEY VALUE OUT [DRAWS=72] [BUILD_DIR=build]
#   e.g. bench/rendered_mc_variant.sh autocal-out/rendered_mc max_fit_residual 45 autocal-out/fit45
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 SOURCE KEY VALUE OUT [DRAWS=72] [BUILD_DIR=build]" >&2
  exit 2
fi
source_dir="$(cd "$1" && pwd)"
key="$2"
value="$3"
out="$4"
draws="${5:-72}"
build="${6:-build}"
src="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

for ((seed = 1; seed <= draws; ++seed)); do
  from="$(readlink -f "$source_dir/vary-$seed")"
  recording="$(readlink -f "$from/recording")"
  if [ ! -f "$recording/recording.yaml" ] || [ ! -f "$from/settled/result.yaml" ]; then
    echo "$from: no rendered recording and settled-only run (run bench/rendered_mc.sh $draws $source_dir first)" >&2
    exit 1
  fi
  to="$out/vary-$seed"
  mkdir -p "$to/recording"
  for f in "$recording"/*; do
    case "$(basename "$f")" in recording.yaml | motion.yaml | settled.yaml) ;; *) ln -sfn "$(readlink -f "$f")" "$to/recording/" ;; esac
  done
  # The recording's config holds every key: KEY's line in tracker.motion is replaced.
  awk -v key="$key" -v value="$value" '
    /^tracker:$/ { in_tracker = 1 } /^[a-z]/ && !/^tracker:$/ { in_tracker = 0 }
    in_tracker && /^  motion:$/ { in_motion = 1; print; next }
    in_motion && /^  [a-z]/ { in_motion = 0 }
    in_motion && $1 == key ":" { print "    " key ": " value; done = 1; next }
    { print }
    END { if (!done) exit 3 }' "$recording/recording.yaml" > "$to/recording/recording.yaml" ||
    { echo "$recording/recording.yaml: no tracker.motion.$key to set" >&2; exit 1; }
  ln -sfn "$(readlink -f "$from/settled")" "$to/settled"
  for f in plan.csv config.yaml; do [ -e "$from/$f" ] && ln -sfn "$(readlink -f "$from/$f")" "$to/$f"; done
done
exec bash "$src/bench/rendered_mc.sh" "$draws" "$out" "$build"
