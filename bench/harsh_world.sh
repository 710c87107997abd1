#!/usr/bin/env bash
# The default experiment's recording altered the way real cameras and rooms
# alter images, each alteration on its own and as the recording.world
# presets (docs/RECORDING.md): rendered, tracked and calibrated with
# `autocal run` as a user would, then graded against the rendered truth.
# One line per kind: configurations found of those both cameras see, the
# tips' error (bench/track_error.py), σ̂, the worst free parameters against
# the truth (bench/vs_truth.py), the tips' mean error along the pointer
# (bench/along_pointer.py) and what `run` said of its validation.
# About a minute a kind on two cores.
#
#   bench/harsh_world.sh OUT [KIND …]      (default: every kind)
#   AUTOCAL=path/to/autocal bench/harsh_world.sh …   (default: build/app/autocal)
#   REUSE=1 bench/harsh_world.sh OUT …     tracks and calibrates OUT's recordings again
#                                         (another build's tracker on the same frames)
#   SEED=N bench/harsh_world.sh OUT …      renders with recording seed N (default 1): another
#                                         draw of the same rig's noise (bench/harsh_mc.sh)
#   PLAN_SEED=N bench/harsh_world.sh OUT … plans the configurations with seed N (default 3):
#                                         another draw of where the arm goes
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
autocal=${AUTOCAL:-$root/build/app/autocal}
out=${1:?usage: bench/harsh_world.sh OUT [KIND ...]}
shift
kinds=("$@")
[ ${#kinds[@]} -gt 0 ] || kinds=(clean soft sensor jpeg exposure flicker vignetting reflection lab factory harsh)
mkdir -p "$out"
# The keys each kind adds after the recording's seed; the presets and the
# sensor's noise replace the default's own sensor_noise line.
keys() {
  case $1 in
    clean) ;;
    soft) echo "defocus: 1.0" ;;
    sensor) echo "sensor_noise: 3.0"; echo "shot_noise: 4.0" ;;
    jpeg) echo "jpeg_quality: 70" ;;
    exposure) echo "exposure_step: 0.3"; echo "exposure_step_at: 30"; echo "auto_exposure: 2" ;;
    flicker) echo "flicker: 0.05" ;;
    vignetting) echo "vignetting: 0.35" ;;
    reflection) echo "distractor: true"; echo "distractor_radius: 0.008" ;;
    lab|factory|harsh) echo "world: $1" ;;
    *) echo "harsh_world.sh: unknown kind $1" >&2; exit 2 ;;
  esac
}
for kind in "${kinds[@]}"; do
  config=$out/$kind.yaml
  added=$(keys "$kind" | sed 's/^/      /')
  case $kind in sensor|lab|factory|harsh) drop=1 ;; *) drop= ;; esac
  awk -v added="$added" -v drop="$drop" -v seed="${SEED:-1}" -v plan_seed="${PLAN_SEED:-3}" '
    drop && /^      sensor_noise: / { next }
    /^      seed: 1$/ { sub(/1$/, seed) }
    /^  seed: 3$/ { sub(/3$/, plan_seed) }
    { print }
    /^      seed: [0-9]+$/ && added != "" { print added }' "$root/samples/default.yaml" > "$config"
  if [ "${REUSE:-0}" != 1 ] || [ ! -f "$out/$kind/recording.yaml" ]; then
    "$autocal" simulate "$config" --force --out "$out/$kind" > "$out/$kind.simulate.log" 2>&1
  fi
  rm -rf "$out/$kind/run"
  "$autocal" run "$out/$kind/recording.yaml" --out "$out/$kind/run" > "$out/$kind.run.log" 2>&1 || true
  visible=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
                     $c["visible_left"] == 1 && $c["visible_right"] == 1 { ++n } END { print n + 0 }' \
            "$out/$kind/truth_samples.csv")
  errors=$(/usr/bin/python3 "$root/bench/track_error.py" "$out/$kind/truth_samples.csv" "$out/$kind/run/samples.csv" |
           sed 's/^[^:]*: //')
  # The pointer's direction in the images: the truth, and the truth with
  # the pointer (arm.6.a) a centimetre shorter.
  sed 's/^\(      arm\.6\.a:\).*/\1 0.09/' "$config" > "$out/$kind.short.yaml"
  "$autocal" predict "$config" --truth --samples "$out/$kind/truth_samples.csv" --out "$out/$kind.truth.csv" > /dev/null
  "$autocal" predict "$out/$kind.short.yaml" --truth --samples "$out/$kind/truth_samples.csv" \
    --out "$out/$kind.short.csv" > /dev/null
  along=$(/usr/bin/python3 "$root/bench/along_pointer.py" "$out/$kind/truth_samples.csv" "$out/$kind.truth.csv" \
          "$out/$kind.short.csv" "$out/$kind/run/samples.csv")
  grade=$(/usr/bin/python3 "$root/bench/vs_truth.py" "$out/$kind/run/result.yaml" "$out/$kind/truth.yaml")
  sigma=$(grep -o 'σ̂ [0-9.]* px' "$out/$kind.run.log" | head -1 || true)
  said=$(grep -o 'the calibration [a-zA-Z ]*' "$out/$kind.run.log" | head -1 || true)
  echo "$kind: of $visible visible, $errors; $along; $sigma; $grade; $said"
done
