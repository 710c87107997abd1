#!/usr/bin/env bash
# Monte Carlo over rendered recordings (issue 14): the default experiment
# rendered DRAWS times, draw i with recording seed i (other sensor and encoder
# noise) and, with PLANS=vary (the default), plan seed i too: another 60
# planned configurations of the same true rig, so that each configuration's
# own tracking error (the tip's shading, the pointer beside it, the
# background behind a streak), fixed for a given configuration, varies
# between draws as it would between users. PLANS=fixed keeps samples/
# default.yaml's plan. Each draw is tracked and calibrated by `autocal run`,
# once settled-only (samples/default.yaml as it is) and once with the moving
# arm's frames (tracker.motion on, the clock offsets free, loss_scale 0.3 px:
# docs/TRACKER.md's motion run). Per parameter, over the draws: z = error /
# reported std; its std (1 for an honest std) and mean (0 without bias); per
# kind the range of that std over the parameters, the intrinsics' median,
# and the RMS and largest |mean z|. About 60 s a run on a 2-core machine.
# Usage: bench/rendered_mc.sh [DRAWS=8] [OUT=autocal-out/rendered_mc] [BUILD_DIR=build] [PLANS=vary]
set -euo pipefail
draws="${1:-8}"
out="${2:-autocal-out/rendered_mc}"
build="$(cd "${3:-build}" && pwd)"
plans="${4:-vary}"
case "$plans" in vary|fixed) ;; *) echo "PLANS is vary or fixed, not '$plans'" >&2; exit 2 ;; esac
src="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

# The config of one kind and seed: the recording's seed line replaced.
config() {
  local kind=$1 seed=$2
  awk -v seed="$seed" -v kind="$kind" -v plans="$plans" '
    /^    recording:/ { in_recording = 1 }
    in_recording && /^      seed:/ { sub(/seed: [0-9]+/, "seed: " seed); in_recording = 0 }
    /^plan:/ { in_plan = 1 }
    in_plan && plans == "vary" && /^  seed:/ { sub(/seed: [0-9]+/, "seed: " seed); in_plan = 0 }
    kind == "motion" && /^  loss_scale: 0.03$/ { print "  loss_scale: 0.3"; print "  time_offset: {free: true}"; next }
    { print }
    END { if (kind == "motion") { print "tracker:"; print "  motion: {enabled: true}" } }
  ' "$src/samples/default.yaml"
}

for kind in settled motion; do
  for ((seed = 1; seed <= draws; ++seed)); do
    dir="$out/$kind-$plans-$seed"
    [ -f "$dir/summary.md" ] && continue  # done in an earlier call
    config "$kind" "$seed" > "$dir.yaml"
    echo "$kind, seed $seed ($plans plans) …" >&2
    "$build/app/autocal" run "$dir.yaml" --out "$dir" > "$dir.log" 2>&1 || echo "  failed: $dir.log" >&2
  done
done

# summary.md's parameter rows: | name | estimate | std | truth |
for kind in settled motion; do
  for ((seed = 1; seed <= draws; ++seed)); do
    awk -v kind="$kind" -v seed="$seed" -F'|' '
      NF >= 6 && $2 ~ /^ (arm|head|left|right)\./ {
        name = $2; gsub(/ /, "", name)
        est = $3 + 0; std = $4 + 0; truth = $5 + 0
        if (std > 0) printf "%s %d %s %.17g %.17g\n", kind, seed, name, est - truth, std
      }' "$out/$kind-$plans-$seed/summary.md"
  done
done > "$out/errors.txt"

awk '
  { k = $1 "|" $3; z = $4 / $5; n[k]++; s[k] += z; ss[k] += z * z; kinds[$1] = 1; names[k] = $3 }
  END {
    for (k in n) {
      m = n[k]; mean = s[k] / m; var = (ss[k] - m * mean * mean) / (m - 1); sz = sqrt(var > 0 ? var : 0)
      split(k, p, "|"); kind = p[1]
      bias = mean < 0 ? -mean : mean
      if (!(kind in lo) || sz < lo[kind]) lo[kind] = sz
      if (!(kind in hi) || sz > hi[kind]) { hi[kind] = sz; worst[kind] = names[k] }
      if (!(kind in big) || bias > big[kind]) { big[kind] = bias; biggest[kind] = names[k] }
      np[kind]++; sum[kind] += sz; bias2[kind] += mean * mean
      if (names[k] ~ /^(left|right)\.(f|aspect|u_off|v_off|k1|k2)$/) intr[kind, ++ni[kind]] = sz
      printf "%-8s %-22s std(z) %.2f  mean(z) %+.2f\n", kind, names[k], sz, mean
      draws[kind] = m
    }
    for (kind in kinds) {
      c = ni[kind]
      for (i = 1; i <= c; ++i) w[i] = intr[kind, i]
      for (i = 1; i <= c; ++i) for (j = i + 1; j <= c; ++j) if (w[j] < w[i]) { t = w[i]; w[i] = w[j]; w[j] = t }
      imed = c % 2 ? w[(c + 1) / 2] : 0.5 * (w[c / 2] + w[c / 2 + 1])
      printf "== %s (%d draws, %d parameters): std of error/std %.2f–%.2f, mean %.2f (worst %s), intrinsics median %.2f; mean error/std RMS %.2f (%.2f expected unbiased), largest %.2f (%s)\n",
             kind, draws[kind], np[kind], lo[kind], hi[kind], sum[kind] / np[kind], worst[kind], imed,
             sqrt(bias2[kind] / np[kind]), 1 / sqrt(draws[kind]), big[kind], biggest[kind]
    }
  }' "$out/errors.txt" | sort

# Against the checkerboard: each draw's worst intrinsic std (both cameras)
# over a 9×6 board's in 20 views (bench/board.h: same camera, OpenCV's
# calibrateCamera) whose corners have the noise of a settled tip: that
# draw's settled-only σ̂. Median and range over the draws, per kind.
if [ -x "$build/bench/autocal_bench_motion" ]; then
  "$build/bench/autocal_bench_motion" board > "$out/board.txt"
  for ((seed = 1; seed <= draws; ++seed)); do
    awk -v seed="$seed" '/^image_sigma:/ { print "sigma", seed, $2 }' "$out/settled-$plans-$seed/result.yaml"
  done > "$out/board_sigma.txt"
  awk '
    FILENAME ~ /board\.txt$/ { per_px[$2] = $3; next }
    FILENAME ~ /board_sigma\.txt$/ { sigma[$2] = $3; next }
    ($3 in per_px) && sigma[$2] > 0 {
      r = $5 / (per_px[$3] * sigma[$2]); k = $1 "|" $2
      if (!(k in worst) || r > worst[k]) { worst[k] = r; name[k] = $3 }
    }
    END {
      for (k in worst) { split(k, p, "|"); n[p[1]]++; v[p[1], n[p[1]]] = worst[k]; names[p[1]] = names[p[1]] " " name[k] }
      for (kind in n) {
        m = n[kind]
        for (i = 1; i <= m; ++i) w[i] = v[kind, i]
        for (i = 1; i <= m; ++i) for (j = i + 1; j <= m; ++j) if (w[j] < w[i]) { t = w[i]; w[i] = w[j]; w[j] = t }
        med = m % 2 ? w[(m + 1) / 2] : 0.5 * (w[m / 2] + w[m / 2 + 1])
        printf "== board, %s: worst intrinsic std over the board'"'"'s, median %.2f (%.2f–%.2f over %d draws; worst:%s)\n",
               kind, med, w[1], w[m], m, names[kind]
      }
    }' "$out/board.txt" "$out/board_sigma.txt" "$out/errors.txt" | sort
fi
