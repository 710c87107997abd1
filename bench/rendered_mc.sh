#!/usr/bin/env bash
# Monte Carlo over rendered recordings (issue 14): the default experiment
# rendered DRAWS times with recording seeds 1…DRAWS (the same true rig and
# configurations; other sensor and encoder noise), each tracked and
# calibrated by `autocal run`, once settled-only (samples/default.yaml as it
# is) and once with the moving arm's frames (tracker.motion on, the clock
# offsets free, loss_scale 0.3 px: docs/TRACKER.md's motion run). Per
# parameter: the empirical std of the estimate's error over the draws against
# the median reported std, and the mean error in reported stds; per kind the
# range of that ratio over the parameters, the largest |mean error|, and the
# intrinsics' median ratio. About 45 s a run on a 2-core machine.
# Usage: bench/rendered_mc.sh [DRAWS=8] [OUT=autocal-out/rendered_mc] [BUILD_DIR=build]
set -euo pipefail
draws="${1:-8}"
out="${2:-autocal-out/rendered_mc}"
build="$(cd "${3:-build}" && pwd)"
src="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

# The config of one kind and seed: the recording's seed line replaced.
config() {
  local kind=$1 seed=$2
  awk -v seed="$seed" -v kind="$kind" '
    /^    recording:/ { in_recording = 1 }
    in_recording && /^      seed:/ { sub(/seed: [0-9]+/, "seed: " seed); in_recording = 0 }
    kind == "motion" && /^  loss_scale: 0.03$/ { print "  loss_scale: 0.3"; print "  time_offset: {free: true}"; next }
    { print }
    END { if (kind == "motion") { print "tracker:"; print "  motion: {enabled: true}" } }
  ' "$src/samples/default.yaml"
}

for kind in settled motion; do
  for ((seed = 1; seed <= draws; ++seed)); do
    dir="$out/$kind-$seed"
    [ -f "$dir/summary.md" ] && continue  # done in an earlier call
    config "$kind" "$seed" > "$out/$kind-$seed.yaml"
    echo "$kind, seed $seed …" >&2
    "$build/app/autocal" run "$out/$kind-$seed.yaml" --out "$dir" > "$dir.log" 2>&1 || true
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
      }' "$out/$kind-$seed/summary.md"
  done
done > "$out/errors.txt"

awk '
  { k = $1 "|" $3; n[k]++; s[k] += $4; ss[k] += $4 * $4; std[k, n[k]] = $5; kinds[$1] = 1; names[k] = $3 }
  END {
    for (k in n) {
      m = n[k]; mean = s[k] / m; var = (ss[k] - m * mean * mean) / (m - 1); emp = sqrt(var > 0 ? var : 0)
      # the median reported std
      for (i = 1; i <= m; ++i) v[i] = std[k, i]
      for (i = 1; i <= m; ++i) for (j = i + 1; j <= m; ++j) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
      med = m % 2 ? v[(m + 1) / 2] : 0.5 * (v[m / 2] + v[m / 2 + 1])
      split(k, p, "|"); kind = p[1]
      ratio = emp / med; bias = (mean < 0 ? -mean : mean) / med
      if (!(kind in lo) || ratio < lo[kind]) lo[kind] = ratio
      if (!(kind in hi) || ratio > hi[kind]) { hi[kind] = ratio; worst[kind] = names[k] }
      if (!(kind in big) || bias > big[kind]) { big[kind] = bias; biggest[kind] = names[k] }
      if (names[k] ~ /^(left|right)\.(f|aspect|u_off|v_off|k1|k2)$/) intr[kind, ++ni[kind]] = ratio
      printf "%-8s %-22s emp/pred %.2f  mean/std %+.2f  pred %.3g\n", kind, names[k], ratio, mean / med, med
      draws[kind] = m
    }
    for (kind in kinds) {
      c = ni[kind]
      for (i = 1; i <= c; ++i) w[i] = intr[kind, i]
      for (i = 1; i <= c; ++i) for (j = i + 1; j <= c; ++j) if (w[j] < w[i]) { t = w[i]; w[i] = w[j]; w[j] = t }
      imed = c % 2 ? w[(c + 1) / 2] : 0.5 * (w[c / 2] + w[c / 2 + 1])
      printf "== %s (%d draws): empirical over predicted std %.2f–%.2f (worst %s), intrinsics median %.2f; largest |mean error| %.2f std (%s)\n",
             kind, draws[kind], lo[kind], hi[kind], worst[kind], imed, big[kind], biggest[kind]
    }
  }' "$out/errors.txt" | sort
