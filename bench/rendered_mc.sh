#!/usr/bin/env bash
# Monte Carlo over rendered recordings: the default experiment (or CONFIG)
# rendered DRAWS times, draw i with recording seed i (other sensor and encoder
# noise) and, with PLANS=vary (the default), plan seed i too: another 60
# planned configurations of the same true rig, so that each configuration's
# own tracking error (the tip's shading, the pointer beside it, the
# background behind a streak), fixed for a given configuration, varies
# between draws as it would between users. PLANS=fixed keeps samples/
# default.yaml's plan. Each draw is rendered once (`autocal simulate`, about
# 45 s on a 2-core machine) and then tracked and calibrated twice (`autocal
# track`, `autocal calibrate`, about 5 s each): settled-only (samples/
# default.yaml's tracker and solver) and with the moving arm's frames
# (tracker.motion on, the clock offsets free, loss_scale 0.3 px: docs/
# TRACKER.md's motion run). A draw's folder is reused where it holds its
# recording or result. Per parameter, over the draws: z = error / reported
# std; its std (1 for an honest std) and mean (0 without bias); per kind the
# range of that std over the parameters, the intrinsics' median, and the RMS
# and largest |mean z|; then the worst intrinsic against the checkerboard:
# the board of bench/board.h with corner noise at the draws' σ̂, and the
# board rendered (bench/rendered_board.cc, when built).
# Usage: [CONFIG=samples/default.yaml] bench/rendered_mc.sh [DRAWS=8] [OUT=autocal-out/rendered_mc] [BUILD_DIR=build] [PLANS=vary]
#   CONFIG: another simulated config with a planned recording, such as
#   samples/fisheye_head.yaml (its tracker: section gains the motion key).
set -euo pipefail
draws="${1:-8}"
out="${2:-autocal-out/rendered_mc}"
build="$(cd "${3:-build}" && pwd)"
plans="${4:-vary}"
case "$plans" in vary|fixed) ;; *) echo "PLANS is vary or fixed, not '$plans'" >&2; exit 2 ;; esac
src="$(cd "$(dirname "$0")/.." && pwd)"
config_file="${CONFIG:-$src/samples/default.yaml}"
autocal="$build/app/autocal"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

# The motion run's config of one seed: the recording's (and the plan's)
# seed line replaced, the moving arm's keys added.
config() {
  local seed=$1
  awk -v seed="$seed" -v plans="$plans" '
    /^    recording:/ { in_recording = 1 }
    in_recording && /^      seed:/ { sub(/seed: [0-9]+/, "seed: " seed); in_recording = 0 }
    /^plan:/ { in_plan = 1 }
    in_plan && plans == "vary" && /^  seed:/ { sub(/seed: [0-9]+/, "seed: " seed); in_plan = 0 }
    /^  loss_scale: 0.03$/ { print "  loss_scale: 0.3"; print "  time_offset: {free: true}"; next }
    /^tracker:/ { print; print "  motion: {enabled: true}"; tracker = 1; next }
    { print }
    END { if (!tracker) { print "tracker:"; print "  motion: {enabled: true}" } }
  ' "$config_file"
}

for ((seed = 1; seed <= draws; ++seed)); do
  dir="$out/$plans-$seed"
  mkdir -p "$dir"
  if [ ! -f "$dir/recording/truth.yaml" ]; then
    config "$seed" > "$dir/config.yaml"
    echo "seed $seed ($plans plans): rendering …" >&2
    "$autocal" simulate "$dir/config.yaml" --out "$dir/recording" --force > "$dir/simulate.log" 2>&1 ||
      { echo "  failed: $dir/simulate.log" >&2; continue; }
    "$autocal" plan "$dir/config.yaml" --out "$dir/plan.csv" > "$dir/plan.log" 2>&1 || true
  fi
  # The recording's own config (recording.yaml) holds every key: the motion
  # run's as written, the settled-only run's with motion off and
  # samples/default.yaml's solver.
  for kind in settled motion; do
    [ -f "$dir/$kind/result.yaml" ] && continue
    mkdir -p "$dir/$kind"
    if [ "$kind" = motion ]; then
      cp "$dir/recording/recording.yaml" "$dir/recording/$kind.yaml"
    else
      sed -e 's/^    enabled: true$/    enabled: false/' -e 's/^  loss_scale: 0.3$/  loss_scale: 0.03/' \
        -e 's/^  time_offset: {free: true, start: 0\(, drift: false\)\{0,1\}}$/  time_offset: {free: false, start: 0}/' \
        "$dir/recording/recording.yaml" > "$dir/recording/$kind.yaml"
    fi
    echo "seed $seed: $kind …" >&2
    "$autocal" track "$dir/recording/$kind.yaml" --out "$dir/$kind/samples.csv" > "$dir/$kind/track.log" 2>&1 &&
      "$autocal" calibrate "$dir/recording/$kind.yaml" --samples "$dir/$kind/samples.csv" \
        --out "$dir/$kind/result.yaml" > "$dir/$kind/calibrate.log" 2>&1 ||
      echo "  failed: $dir/$kind/*.log" >&2
  done
done

# result.yaml's and truth.yaml's parameter rows: `  name: {value: v, std: s, free: true…}`.
params() {
  awk '/^  (arm|head|left|right)\.[a-z_0-9.]+: \{value: / {
    name = $1; sub(/:$/, "", name); v = $3; sub(/,$/, "", v); s = $5; sub(/,$/, "", s); f = $7; sub(/[,}]$/, "", f)
    print name, v, s, f }' "$1"
}
for kind in settled motion; do
  for ((seed = 1; seed <= draws; ++seed)); do
    dir="$out/$plans-$seed"
    [ -f "$dir/$kind/result.yaml" ] || continue
    # The clock offsets are left out: their truth is the recording's, not truth.yaml's.
    join <(params "$dir/recording/truth.yaml" | sort) <(params "$dir/$kind/result.yaml" | sort) |
      awk -v kind="$kind" -v seed="$seed" '$7 == "true" && $6 != "~" && $1 !~ /time_offset$/ {
        printf "%s %d %s %.17g %.17g\n", kind, seed, $1, $5 - $2, $6 }'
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
# draw's settled-only σ̂. Median and range over the draws, per kind. Then
# the same without the reported std: each intrinsic's RMS error over the
# draws against the board's std at the draws' median σ̂, the worst of them.
# The default experiment's cameras only (autocal_bench_motion board).
if [ -x "$build/bench/autocal_bench_motion" ] && [ "$config_file" -ef "$src/samples/default.yaml" ]; then
  "$build/bench/autocal_bench_motion" board > "$out/board.txt"
  for ((seed = 1; seed <= draws; ++seed)); do
    f="$out/$plans-$seed/settled/result.yaml"
    [ -f "$f" ] && awk -v seed="$seed" '/^image_sigma:/ { print "sigma", seed, $2 }' "$f"
  done > "$out/board_sigma.txt"
  awk '
    FILENAME ~ /board\.txt$/ { per_px[$2] = $3; next }
    FILENAME ~ /board_sigma\.txt$/ { sigma[$2] = $3; all[++ns] = $3; next }
    ($3 in per_px) && sigma[$2] > 0 {
      r = $5 / (per_px[$3] * sigma[$2]); k = $1 "|" $2
      if (!(k in worst) || r > worst[k]) { worst[k] = r; name[k] = $3 }
      e2[$1 "|" $3] += $4 * $4; ne[$1 "|" $3]++
    }
    END {
      for (i = 1; i <= ns; ++i) for (j = i + 1; j <= ns; ++j) if (all[j] < all[i]) { t = all[i]; all[i] = all[j]; all[j] = t }
      ms = ns % 2 ? all[(ns + 1) / 2] : 0.5 * (all[ns / 2] + all[ns / 2 + 1])
      for (k in worst) { split(k, p, "|"); n[p[1]]++; v[p[1], n[p[1]]] = worst[k] }
      for (kind in n) {
        m = n[kind]
        for (i = 1; i <= m; ++i) w[i] = v[kind, i]
        for (i = 1; i <= m; ++i) for (j = i + 1; j <= m; ++j) if (w[j] < w[i]) { t = w[i]; w[i] = w[j]; w[j] = t }
        med = m % 2 ? w[(m + 1) / 2] : 0.5 * (w[m / 2] + w[m / 2 + 1])
        honest = 0; hname = ""
        for (k in e2) {
          split(k, p, "|"); if (p[1] != kind) continue
          h = sqrt(e2[k] / ne[k]) / (per_px[p[2]] * ms)
          if (h > honest) { honest = h; hname = p[2] }
        }
        printf "== board, %s: worst intrinsic std over the board'"'"'s, median %.2f (%.2f–%.2f over %d draws); worst RMS error over the draws over the board'"'"'s std at the median σ̂ %.4f px: %.2f (%s)\n",
               kind, med, w[1], w[m], m, ms, honest, hname
      }
    }' "$out/board.txt" "$out/board_sigma.txt" "$out/errors.txt" | sort
fi

# Against the checkerboard rendered (bench/rendered_board.cc): the board drawn
# through the same true cameras (CONFIG's: a pinhole or an equidistant
# fisheye, cv::fisheye::calibrate then) with the recording's sensor noise and codec,
# its corners found by OpenCV, over 40 draws of 20 views (made once per OUT,
# about 6 min). Each intrinsic's RMS error over the draws against the
# board's RMS error, the worst of them per kind: no σ̂ enters.
if [ -x "$build/bench/autocal_bench_board" ]; then
  if [ ! -f "$out/board_rendered.txt" ]; then
    echo "rendering the checkerboard (40 draws) …" >&2
    "$build/bench/autocal_bench_board" 40 "$config_file" 1 "$out/board_rendered" \
      > "$out/board_rendered.log" 2> /dev/null || echo "  failed: $out/board_rendered.log" >&2
  fi
  # The reported std against the board's RMS error here; the RMS errors
  # themselves, intrinsic by intrinsic, in bench/board_table.py's table.
  [ -f "$out/board_rendered.txt" ] && awk '
    FILENAME ~ /board_rendered\.txt$/ { b2[$3] += $4 * $4; nb[$3]++; next }
    { s[$1 "|" $2 "|" $3] = $5; kinds[$1] = 1; seeds[$2] = 1 }
    END {
      for (kind in kinds) {
        m = 0
        for (seed in seeds) {
          w = -1
          for (name in nb) if ((kind "|" seed "|" name) in s) { r = s[kind "|" seed "|" name] / sqrt(b2[name] / nb[name]); if (r > w) w = r }
          if (w >= 0) v[++m] = w
        }
        for (i = 1; i <= m; ++i) for (j = i + 1; j <= m; ++j) if (v[j] < v[i]) { t = v[i]; v[i] = v[j]; v[j] = t }
        med = m % 2 ? v[(m + 1) / 2] : 0.5 * (v[m / 2] + v[m / 2 + 1])
        printf "== rendered board, %s: worst intrinsic std over the rendered board'"'"'s RMS error, median %.2f (%.2f–%.2f over %d draws)\n",
               kind, med, v[1], v[m], m
      }
    }' "$out/board_rendered.txt" "$out/errors.txt" | sort
  [ -f "$out/board_rendered.txt" ] && "$src/bench/board_table.py" "$out"
fi
